//! The bitrock FMU binary: every FMI 2.0 Co-Simulation function for [`fmu_bitrock::BitRock`].
fmi2::export_fmu!(fmu_bitrock::BitRock);
