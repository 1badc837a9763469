"""The paper's three experiments as scenario files."""
