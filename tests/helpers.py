"""Shared test data: the SPEC §6 robot, written out independently of the shipped files."""

import numpy as np

BASE = np.array([[-9, 9, 0], [9, 9, 0], [12, -3, 0], [3, -13, 0], [-3, -13, 0], [-12, -3, 0]], float)
PLATFORM = np.array([[-3, 7, 0], [3, 7, 0], [7, -1, 0], [4, -6, 0], [-4, -6, 0], [-7, -1, 0]], float)
