//! Tangential contact history ("springs"), keyed by identity (docs/architecture.md, rule 4).
//!
//! Each particle owns the springs of its contacts with higher-id particles and with
//! walls, in a fixed-capacity list: a full list is an error, never a silent drop. The
//! order inside a list never matters (lookups are by key; the state hash sorts).

use glam::DVec3;

/// Most contacts one particle may own.
pub const MAX_SPRINGS: usize = 24;

/// Keys at or above this value name walls: `WALL_KEY + wall index`.
pub const WALL_KEY: u32 = 0xFFFF_0000;

/// One tangential spring ξ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    /// Partner: the other particle's id, or `WALL_KEY + wall index`.
    pub key: u32,
    /// Step at which the contact was last seen (stale springs are dropped).
    pub stamp: u32,
    /// Tangential displacement ξ, m.
    pub xi: DVec3,
}

/// The springs one particle owns.
pub type SpringList = heapless::Vec<Spring, MAX_SPRINGS>;

/// The spring for `key`, created with ξ = 0 if new; `None` when the list is full.
#[inline]
pub fn spring_for(list: &mut SpringList, key: u32, stamp: u32) -> Option<&mut Spring> {
    if let Some(k) = list.iter().position(|s| s.key == key) {
        let s = &mut list[k];
        s.stamp = stamp;
        return Some(s);
    }
    list.push(Spring {
        key,
        stamp,
        xi: DVec3::ZERO,
    })
    .ok()?;
    list.last_mut()
}

/// Drop the springs not seen at step `stamp` (their contacts have ended).
#[inline]
pub fn drop_stale(list: &mut SpringList, stamp: u32) {
    // Most steps end no contact: scan first, compact only when needed.
    if list.iter().any(|s| s.stamp != stamp) {
        list.retain(|s| s.stamp == stamp);
    }
}
