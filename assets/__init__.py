"""Robot description files (URDF) shipped with the testbed."""
