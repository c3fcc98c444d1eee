//! The seed's Model 1, the non-weight-bearing active extension, as a run:
//! the knee assembled from its files ([`setup`]), the leg the runtime
//! integrates ([`leg`]), consistent starting states ([`pose`]), the contact
//! forces read from the multipliers ([`contact`]), the flexion controller
//! ([`flexion_control`]), the ligament preloads ([`preload`]), the run itself ([`run`]) and its quasi-static
//! counterpart ([`statics`]), the reported columns ([`record`]) and the folder a run writes ([`output`]), the
//! integrator the simulation file names ([`stepper`]), what a rest search may spend ([`budget`]);
//! and the seed's velocity-level contacts with the drift they leave ([`drift`]).

pub mod budget;
pub mod calibrate;
pub mod compare;
pub mod contact;
pub mod drift;
pub mod figures;
pub mod flexion_control;
pub mod gap_balance;
pub mod leg;
mod load;
pub mod moments;
pub mod output;
pub mod pose;
pub mod preload;
pub mod record;
pub mod run;
pub mod setup;
pub mod start_pose;
pub mod statics;
pub mod stepper;

pub use contact::Contacts;
pub use leg::{Leg, ND, drive_array, drive_of};
pub use pose::{
    Equilibrium, Placement, PoseError, assemble, constrain_speeds, equilibrium, equilibrium_relaxed, relax_patella,
    settle_patella, starting_guess,
};
pub use setup::{Files, Knee, SetupError, apply_design_settings};
