"""Scenario files shipped with the testbed."""
