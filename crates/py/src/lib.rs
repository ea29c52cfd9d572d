//! `mdl-py` owns the pyo3 extension module `mdlsim`: scenarios, runs, maps as numpy arrays and
//! sweeps for Python users. It is a thin binding over `mdl-agents` and `mdl-core` and must never be a
//! dependency of them.
//!
//! Not built yet: this crate is a placeholder until its issue is worked.
