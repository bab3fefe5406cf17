"""crs_sim: the simulated world (PyBullet) and the robot library backends."""
