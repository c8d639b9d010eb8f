//! The bha FMU binary: every FMI 2.0 Co-Simulation function for [`fmu_bha::Bha`].
fmi2::export_fmu!(fmu_bha::Bha);
