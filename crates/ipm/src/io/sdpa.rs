//! SDPA sparse reader (in progress).
