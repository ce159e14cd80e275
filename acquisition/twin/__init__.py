"""The PyBullet twin of the paper's set-up: the only code that imports pybullet."""
