//! bha unit: physics (no FMI) and, later, its FMU adapter.
