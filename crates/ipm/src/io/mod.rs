//! Readers for the public test-problem formats: SDPA sparse (`.dat-s`) and free MPS.
pub mod mps;
pub mod sdpa;
