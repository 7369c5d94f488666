//! How the Newton matrix's factorisation is reused ([`super::Reuse`]): across iterations
//! and steps while it still contracts well ([`lagged`]), and on uniform rings under the
//! cyclic shift by which a travelling wave has moved since ([`shift`]). Both only change
//! how fast the iteration converges, not what it converges to.

pub(super) mod lagged;
pub(super) mod shift;
