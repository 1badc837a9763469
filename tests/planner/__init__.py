"""Tests of the package at the same path."""
