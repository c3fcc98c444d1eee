//! The bend's tibiofemoral slack lengths, set where it starts: standing at
//! rest.
//!
//! The seed set each exercise's slack lengths from reference strains at
//! the length each ligament has in the pose the exercise starts from
//! (L565) and tuned the bend's apart from the extension's (L1124), where
//! "the ACL had to be loosened significantly in order for the simulation
//! to begin flexion". The bend starts from the leg's standing rest
//! ([`stance`]): found with the upright slack lengths, it is the start
//! pose, and each ligament between femur and tibia takes its reference
//! strain there. The patella's ligaments keep their upright lengths: the
//! patella's rest is set by the quadriceps' load, which stretches its
//! tendon there. The leg is then stood again with its new ligaments.
//!
//! Once, not to a fixed point: set again at each new rest, the slack
//! lengths drift without end (the Axiom's ACL 4-7 % longer and its PCL 2-5 %
//! shorter at each of three rounds, 2026-12-25), as the femur, held AP by
//! no taut ligament at the reference strains, slides further on the insert
//! each time.

use super::stance;
use crate::extension::run::Start;
use crate::extension::setup::{Knee, SetupError};
use crate::params::Body;
use crate::params::shipped;
use crate::params::tissues::StrainPose;
use crate::tissue::ElementKind;

/// Stands the bend's leg at its first flexion ([`stance::place_hip`]) and,
/// when its strains are measured at the start (the design's
/// `[design.bend]`, else the tissue file's `strain_pose`), sets the
/// tibiofemoral ligaments' slack lengths at that rest and stands it again;
/// returns the rest, or `None` for a knee that is not the bend's.
pub fn stand(knee: &mut Knee) -> Result<Option<Start>, SetupError> {
    let Some(rest) = stance::place_hip(knee)? else {
        return Ok(None);
    };
    if knee.tissue_file.strain_pose != StrainPose::Start {
        return Ok(Some(rest));
    }
    knee.start_pose = Some(rest.x);
    let at_rest = knee
        .build_tissues(&knee.tissue_file)
        .map_err(|error| SetupError::Tissues {
            file: shipped::shown(&knee.files.tissues),
            error,
        })?;
    for (element, set_at_rest) in knee.tissues.elements.iter_mut().zip(at_rest.elements) {
        let bodies = [element.path.origin.body, element.path.insertion.body];
        if matches!(element.kind, ElementKind::Ligament { .. })
            && bodies.contains(&Body::Femur)
            && bodies.contains(&Body::Tibia)
        {
            *element = set_at_rest;
        }
    }
    // From the old rest, nearby; from the first guess if Newton's method
    // fails from there.
    stance::place_hip_from(knee, Some(&rest)).or_else(|_| stance::place_hip(knee))
}
