"""The PyBullet twin of the paper's set-up: a simulator wrapper (the only module that imports
pybullet), the rig and the ground truth, composed by the backend."""
