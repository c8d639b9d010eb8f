//! The bitrock_table FMU binary: every FMI 2.0 Co-Simulation function for
//! [`fmu_bitrock_table::BitRockTable`].
fmi2::export_fmu!(fmu_bitrock_table::BitRockTable);
