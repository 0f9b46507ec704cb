//! What the planners are compared with: the paper's DWA baseline ([`dwa`]) and an oracle that says
//! whether an encounter can be kept at R at all ([`escape`]).

pub mod dwa;
pub mod escape;
