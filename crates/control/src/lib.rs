//! Filters, PI/PID, trajectories, force controllers, experiments and statistics.
