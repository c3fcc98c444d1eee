//! The knee models, generated from `models/*.kane` by `build.rs`. Their
//! `Host` traits are answered from the [`crate::geometry`] surfaces and
//! paths; tissue forces enter as the body resultants among their inputs.

/// The seed's Model 1, the non-weight-bearing extension
/// (`models/extension.kane`).
#[allow(clippy::all, missing_docs)]
pub mod extension {
    include!(concat!(env!("OUT_DIR"), "/extension.rs"));
}

/// The same extension with the seed's velocity-level contacts, the contact
/// point's velocity along the surface normal held at zero
/// (`models/extension_normal_angle.kane`), for measuring their drift.
#[allow(clippy::all, missing_docs)]
pub mod extension_normal_angle {
    include!(concat!(env!("OUT_DIR"), "/extension_normal_angle.rs"));
}

/// The seed's Model 2, the weight-bearing deep knee bend
/// (`models/dkb.kane`).
#[allow(clippy::all, missing_docs)]
pub mod dkb {
    include!(concat!(env!("OUT_DIR"), "/dkb.rs"));
}

mod bend_host;
pub mod constants;
mod equations;
mod implant_host;
mod tissue_inputs;

pub use bend_host::{BendHost, Prescribed};
pub use equations::{
    CONTACT_OUTPUTS, Equations, InputSlots, KneeConstants, NC, NH, NO_LOADS, NQ, NU, NX, State, index_of, split,
};
pub use implant_host::ImplantHost;
pub use tissue_inputs::{Resultants, Wrenches, resultant_wrenches};
