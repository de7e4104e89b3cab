//! # iterdig (application crate)
//!
//! The `iterdig` command-line tool and the experiments it runs. The libraries it
//! builds on are `iterdig-model` (arm, hydraulics, inverse model F), `iterdig-soil`,
//! `iterdig-control` (control laws, simulator-free) and `iterdig-sim`.

pub mod error;
pub mod bench;
pub mod inspect;
pub mod util;
