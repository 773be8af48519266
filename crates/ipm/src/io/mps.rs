//! Free MPS reader (in progress).
