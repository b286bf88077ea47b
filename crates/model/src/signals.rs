//! Names and units of the generalized coordinates and the motors, published
//! once for every crate that labels signals (the simulator's samples and
//! metrics, traces, reports).
//!
//! A coordinate keeps its meaning in both phases: `θ1` is the stance
//! (rear) ankle joint, `θ2` the stance knee, `θ3` the hip between the
//! thighs, `θ4` the swing (front) knee, `θ5` the swing (front) ankle, `θ0`
//! the trunk joint, and `φ1` the rear foot's absolute angle (DSP only). In
//! the SSP the stance foot is flat, so `θ1` is also the stance shank's
//! absolute angle. Motor `τ_i` drives coordinate `θ_i`; `φ1` has no motor.

use biped_core::Phase;

/// A generalized coordinate of either phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Coordinate {
    /// Rear foot's absolute angle (DSP only; 0 flat, negative heel up).
    Phi1,
    /// Stance (rear) ankle.
    Theta1,
    /// Stance (rear) knee.
    Theta2,
    /// Hip, between the thighs.
    Theta3,
    /// Swing (front) knee.
    Theta4,
    /// Swing (front) ankle.
    Theta5,
    /// Trunk, relative to the stance thigh.
    Theta0,
}

impl Coordinate {
    /// Every coordinate, in DSP order `[φ1, θ1..θ5, θ0]`.
    pub const ALL: [Coordinate; 7] = [
        Coordinate::Phi1,
        Coordinate::Theta1,
        Coordinate::Theta2,
        Coordinate::Theta3,
        Coordinate::Theta4,
        Coordinate::Theta5,
        Coordinate::Theta0,
    ];

    /// Name as used in CSV columns and JSON keys (`phi1`, `theta1`, …).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Coordinate::Phi1 => "phi1",
            Coordinate::Theta1 => "theta1",
            Coordinate::Theta2 => "theta2",
            Coordinate::Theta3 => "theta3",
            Coordinate::Theta4 => "theta4",
            Coordinate::Theta5 => "theta5",
            Coordinate::Theta0 => "theta0",
        }
    }

    /// What it is, in words.
    #[must_use]
    pub fn description(self) -> &'static str {
        match self {
            Coordinate::Phi1 => "rear foot absolute angle",
            Coordinate::Theta1 => "stance (rear) ankle",
            Coordinate::Theta2 => "stance (rear) knee",
            Coordinate::Theta3 => "hip between the thighs",
            Coordinate::Theta4 => "swing (front) knee",
            Coordinate::Theta5 => "swing (front) ankle",
            Coordinate::Theta0 => "trunk",
        }
    }

    /// Unit of the coordinate (its rate is this per second).
    #[must_use]
    pub fn unit(self) -> &'static str {
        "rad"
    }

    /// The motor that drives it (`None` for the passive `φ1`).
    #[must_use]
    pub fn motor(self) -> Option<Motor> {
        Motor::ALL.into_iter().find(|m| m.coordinate() == self)
    }
}

/// A motor (joint actuator), the same six in both phases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Motor {
    /// Stance (rear) ankle.
    Tau1,
    /// Stance (rear) knee.
    Tau2,
    /// Hip.
    Tau3,
    /// Swing (front) knee.
    Tau4,
    /// Swing (front) ankle.
    Tau5,
    /// Trunk.
    Tau0,
}

impl Motor {
    /// The motors in torque-vector order `[τ1..τ5, τ0]`.
    pub const ALL: [Motor; 6] =
        [Motor::Tau1, Motor::Tau2, Motor::Tau3, Motor::Tau4, Motor::Tau5, Motor::Tau0];

    /// Name as used in CSV columns and JSON keys (`tau1`, …, `tau0`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Motor::Tau1 => "tau1",
            Motor::Tau2 => "tau2",
            Motor::Tau3 => "tau3",
            Motor::Tau4 => "tau4",
            Motor::Tau5 => "tau5",
            Motor::Tau0 => "tau0",
        }
    }

    /// Index in the torque vector `[τ1..τ5, τ0]`.
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }

    /// The coordinate it drives.
    #[must_use]
    pub fn coordinate(self) -> Coordinate {
        Coordinate::ALL[self.index() + 1]
    }

    /// Unit of the torque.
    #[must_use]
    pub fn unit(self) -> &'static str {
        "N m"
    }
}

/// SSP coordinates, in vector order `[θ1..θ5, θ0]`.
pub const SSP_COORDINATES: [Coordinate; 6] = [
    Coordinate::Theta1,
    Coordinate::Theta2,
    Coordinate::Theta3,
    Coordinate::Theta4,
    Coordinate::Theta5,
    Coordinate::Theta0,
];

/// DSP coordinates, in vector order `[φ1, θ1..θ5, θ0]`.
pub const DSP_COORDINATES: [Coordinate; 7] = Coordinate::ALL;

/// The DSP's independent coordinates `β = [φ1, θ1, θ2, θ3, θ0]` (vector
/// order of the reduced model; [`crate::INDEPENDENT`] gives their indices
/// in [`DSP_COORDINATES`]).
pub const DSP_INDEPENDENT: [Coordinate; 5] =
    [Coordinate::Phi1, Coordinate::Theta1, Coordinate::Theta2, Coordinate::Theta3, Coordinate::Theta0];

/// The coordinates of the plant in `phase`, in vector order.
#[must_use]
pub fn coordinates(phase: Phase) -> &'static [Coordinate] {
    match phase {
        Phase::Ssp => &SSP_COORDINATES,
        Phase::Dsp => &DSP_COORDINATES,
    }
}

/// The coordinates a controller of `phase` sees (SSP: all six; DSP: the
/// independent five), in vector order.
#[must_use]
pub fn controlled(phase: Phase) -> &'static [Coordinate] {
    match phase {
        Phase::Ssp => &SSP_COORDINATES,
        Phase::Dsp => &DSP_INDEPENDENT,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The descriptors agree with the index tables the dynamics use.
    #[test]
    fn descriptors_match_the_vector_layouts() {
        for (j, &i) in crate::INDEPENDENT.iter().enumerate() {
            assert_eq!(DSP_INDEPENDENT[j], DSP_COORDINATES[i]);
        }
        for (i, m) in Motor::ALL.into_iter().enumerate() {
            assert_eq!(m.index(), i);
            // in the SSP, motor i drives coordinate i
            assert_eq!(m.coordinate(), SSP_COORDINATES[i]);
            assert_eq!(m.coordinate().motor(), Some(m));
        }
        assert_eq!(Coordinate::Phi1.motor(), None);
        let names: std::collections::BTreeSet<_> = Coordinate::ALL.iter().map(|c| c.name()).collect();
        assert_eq!(names.len(), 7);
    }
}
