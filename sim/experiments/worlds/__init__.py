"""Where worlds come from: random generation, Gazebo SDF files and the BARN protocol."""
