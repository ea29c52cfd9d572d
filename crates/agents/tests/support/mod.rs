//! Code shared by several test files (each includes what it needs).

pub mod fault_matrix;
