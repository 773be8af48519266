//! Interval uncertainty (in progress).
