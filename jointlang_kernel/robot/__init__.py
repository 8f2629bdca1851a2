"""The virtual arm: DH models (arm, models), the controller's polynomial queues, the
acceleration-limited simulator, the recording of a run, its plots and its MATLAB export,
the Robot that ties them together, and the program interface built-ins."""
