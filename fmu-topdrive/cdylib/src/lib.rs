//! The topdrive FMU binary: every FMI 2.0 Co-Simulation function for
//! [`fmu_topdrive::fmu::TopDriveFmu`].
fmi2::export_fmu!(fmu_topdrive::fmu::TopDriveFmu);
