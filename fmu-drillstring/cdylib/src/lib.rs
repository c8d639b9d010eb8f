//! The drillstring FMU binary: every FMI 2.0 Co-Simulation function for
//! [`fmu_drillstring::DrillStringUnit`].
fmi2::export_fmu!(fmu_drillstring::DrillStringUnit);
