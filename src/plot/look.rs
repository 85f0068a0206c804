//! How figures are drawn, as opposed to what was measured: `--scale` and
//! `metro report NAME --set exposure=2 --set error_range=0.5`. A look is set
//! once per process, before any figure is drawn, so a figure tweak costs a
//! re-draw of seconds, never a re-run; what a look changed is said in the
//! report it drew.

use std::sync::RwLock;

use crate::params::{ParamSet, in_range, positive};

crate::params! {
    /// The drawing parameters every report accepts.
    pub struct Look (quick) {
        /// Device pixels per figure pixel of every PNG (the same layout,
        /// sharper: 2 for slides). SVGs are vectors and need none.
        scale: u32 = 1, in_range(1, 4);
        /// Factor on every image's exposure (2 = one stop brighter), on top
        /// of the exposure the experiment chose.
        exposure: f64 = 1.0, positive();
        /// Factor on the value at which every error map's colours saturate
        /// (0.5 = half the range: small errors show brighter).
        error_range: f64 = 1.0, positive();
    }
}

static LOOK: RwLock<Option<Look>> = RwLock::new(None);

/// Draw every figure from now on with `look`.
pub fn set_look(look: Look) {
    *LOOK.write().unwrap_or_else(|e| e.into_inner()) = Some(look);
}

/// The look figures are drawn with (the defaults unless set).
pub fn look() -> Look {
    LOOK.read()
        .unwrap_or_else(|e| e.into_inner())
        .clone()
        .unwrap_or_else(|| Look::defaults(false))
}

impl Look {
    /// An experiment's chosen exposure, as this look draws it.
    pub fn exposure_of(&self, exposure: f64) -> f64 {
        exposure * self.exposure
    }

    /// An error map's chosen saturation value, as this look draws it.
    pub fn range_of(&self, max: f64) -> f64 {
        max * self.error_range
    }

    /// What this look changes in the figures of a report, for its page;
    /// `None` for the defaults (a report re-drawn with them is byte for byte
    /// the one `run` wrote).
    pub fn note(&self) -> Option<String> {
        let d = Look::defaults(false);
        let mut parts = Vec::new();
        if self.exposure != d.exposure {
            parts.push(format!("every image's exposure × {}", self.exposure));
        }
        if self.error_range != d.error_range {
            parts.push(format!("every error map's range × {}", self.error_range));
        }
        (!parts.is_empty()).then(|| {
            format!(
                "Figures re-drawn with {} (`metro report --set`); the numbers are the run's.",
                parts.join(" and ")
            )
        })
    }
}
