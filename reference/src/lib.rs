//! flexloop reference: the dense, non-recursive standard formulation
//! (paper Eq. 117) interpreting any validated model at run time (DESIGN §5).
//! The formulation lands with issue #3.
#![forbid(unsafe_code)]
