//! A downstream-style `no_std` crate that will embed a generated solver in a
//! fixed-step controller loop (issue #5). It already builds without `std`,
//! so CI guards the embedding contract from the start.
#![no_std]
#![forbid(unsafe_code)]
