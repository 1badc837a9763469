"""`SearchTree`: a graph given at once, or drawn when first asked for with the size it was
given."""

import pickle

import networkx as nx
import pytest

from planner import SearchTree


def chain(count: int) -> nx.DiGraph:
    return nx.path_graph(count, create_using=nx.DiGraph)


def test_a_deferred_tree_is_drawn_once_and_only_when_its_graph_is_read():
    drawn = []
    tree = SearchTree.deferred(lambda: drawn.append(1) or chain(4), nodes=4, edges=3, paths=1)
    assert tree.counts() == {"paths": 1, "nodes": 4, "edges": 3}
    assert drawn == []
    assert list(tree.graph.edges) == [(0, 1), (1, 2), (2, 3)]
    assert tree.graph is tree.graph
    assert drawn == [1]
    assert tree.counts() == {"paths": 1, "nodes": 4, "edges": 3}


def test_a_deferred_tree_that_draws_another_size_than_it_was_given_says_so():
    tree = SearchTree.deferred(lambda: chain(4), nodes=5, edges=3, paths=1)
    with pytest.raises(RuntimeError, match="drew 4 nodes and 3 edges, not the 5 and 3"):
        tree.graph  # noqa: B018


def test_a_tree_pickles_with_its_graph_and_equals_its_copy():
    given = SearchTree(chain(3), paths=1, truncated=True, cut="max_nodes 2 reached")
    deferred = SearchTree.deferred(lambda: chain(3), 3, 2, paths=0, cut="time")
    for tree in (given, deferred):
        again = pickle.loads(pickle.dumps(tree))
        assert list(again.graph.edges) == list(tree.graph.edges)
        assert (again.paths, again.truncated, again.cut) == (tree.paths, tree.truncated, tree.cut)
    same = SearchTree(given.graph, paths=1, truncated=True, cut="max_nodes 2 reached")
    assert same == given and hash(same) == hash(given)
    assert SearchTree(given.graph, paths=2) != given
    with pytest.raises(AttributeError):
        given.paths = 3
