//! Several intruders: the paper's priority rule (SPEC §6 "Multiple intruders"),
//! respond to the intruder with the greatest threat state ξ \[29\].

use crate::kinematics::Body;
use crate::law::{command_validated, Command, LawOptions};
use crate::math::Real;
use crate::threat::screen;

/// The intruder chosen by the priority rule and the command against it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Priority {
    /// Index of the intruder in the order they were given.
    pub index: usize,
    /// The command against it (active: u > 0).
    pub command: Command,
}

/// Priority key of a command: ξ, with +∞ for an intruder already inside the
/// protected sphere and closing (the most urgent of all).
fn key(c: &Command) -> Real {
    c.threat.threat_state
}

/// The intruder with the greatest threat state ξ among those the law acts on,
/// and the command against it; `None` when the law acts on none. Ties go to the
/// earlier intruder, so the result does not depend on anything but the order.
/// No allocation: `intruders` is any iterator of bodies.
pub fn select_priority<'a, I>(own: &Body, intruders: I, options: &LawOptions) -> Option<Priority>
where
    I: IntoIterator<Item = &'a Body>,
{
    // Invalid options make every command idle: validate them once.
    options.validate().ok()?;
    let mut best: Option<Priority> = None;
    for (index, intruder) in intruders.into_iter().enumerate() {
        let c = command_validated(own, &screen(own, intruder, options.clearance), options);
        if !c.is_active() {
            continue;
        }
        let better = match &best {
            None => true,
            Some(b) => key(&c) > key(&b.command),
        };
        if better {
            best = Some(Priority { index, command: c });
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::DVec3;

    #[test]
    fn picks_the_greatest_threat_state() {
        let own = Body::new(DVec3::ZERO, DVec3::new(0.0, 5.0, 0.0), 10.0);
        let far = Body::new(DVec3::new(0.0, 45.0, 0.0), DVec3::ZERO, 10.0);
        let near = Body::new(DVec3::new(0.0, 30.0, 0.0), DVec3::ZERO, 10.0);
        let behind = Body::new(DVec3::new(0.0, -30.0, 0.0), DVec3::ZERO, 10.0);
        let list = [far, behind, near];
        let p = select_priority(&own, &list, &LawOptions::with_gain(1.0, 5.0)).unwrap();
        assert_eq!(p.index, 2);
        let none = select_priority(&own, &[behind], &LawOptions::with_gain(1.0, 5.0));
        assert!(none.is_none());
    }
}
