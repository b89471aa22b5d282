//! The profiles a service instance knows, by name and version.

use super::{
    ProfileChange, WeightingProfile, nominal_v1, nominal_v2, nominal_v3, nominal_v4,
    tabulated_nominal_profiles,
};

/// Profiles by name and version; `name` alone selects the latest version.
#[derive(Debug)]
pub struct ProfileCatalogue {
    profiles: Vec<WeightingProfile>,
}

impl ProfileCatalogue {
    /// The built-in profiles, their TM_L read from the tables this build carries
    /// (`nominal_tables`, which a test recomputes): microseconds, so a service is ready at once.
    pub fn built_in() -> Self {
        let [v1, v2, v3] = tabulated_nominal_profiles();
        // v4 is v3's TM_L and building with the paper's W_m: assembled, not recomputed.
        let v4 = WeightingProfile {
            tabulated: v3.tabulated,
            ..nominal_v4(&v3)
        };
        Self::from_profiles(vec![v1, v2, v3, v4])
    }

    /// The built-in profiles computed now from first principles (side by side; a second or two
    /// of both cores): what the tables of [`ProfileCatalogue::built_in`] are checked against.
    pub fn computed() -> Self {
        let (v1, v2, v3) = std::thread::scope(|scope| {
            let v1 = scope.spawn(nominal_v1);
            let v2 = scope.spawn(nominal_v2);
            let v3 = nominal_v3();
            (
                v1.join().expect("profile v1 does not panic"),
                v2.join().expect("profile v2 does not panic"),
                v3,
            )
        });
        let v4 = nominal_v4(&v3);
        Self::from_profiles(vec![v1, v2, v3, v4])
    }

    /// A catalogue of these profiles; each version's change from the previous one of its name is
    /// filled in.
    pub fn from_profiles(mut profiles: Vec<WeightingProfile>) -> Self {
        let changes: Vec<Option<ProfileChange>> = profiles
            .iter()
            .map(|p| {
                let previous = profiles
                    .iter()
                    .filter(|q| q.id == p.id && q.version < p.version)
                    .max_by_key(|q| q.version)?;
                let change = |component: fn(&super::ProfileBand) -> f64| {
                    p.bands
                        .iter()
                        .filter_map(|b| {
                            let old = previous.bands.iter().find(|o| o.band == b.band)?;
                            Some((b.band, component(b) - component(old)))
                        })
                        .collect()
                };
                Some(ProfileChange {
                    from_version: previous.version,
                    line_transfer_mobility_db: change(|b| b.line_transfer_mobility_db),
                    wm_db: change(|b| b.wm_db),
                })
            })
            .collect();
        for (profile, change) in profiles.iter_mut().zip(changes) {
            profile.change_from_previous = change;
        }
        Self { profiles }
    }

    pub fn all(&self) -> &[WeightingProfile] {
        &self.profiles
    }

    /// Whether no other version of the same name is newer.
    pub fn is_latest(&self, profile: &WeightingProfile) -> bool {
        self.profiles
            .iter()
            .all(|p| p.id != profile.id || p.version <= profile.version)
    }

    /// Resolves `name` or `name@version`.
    pub fn resolve(&self, selector: &str) -> Option<&WeightingProfile> {
        match selector.split_once('@') {
            Some((name, version)) => {
                let version: u32 = version.parse().ok()?;
                self.profiles
                    .iter()
                    .find(|p| p.id == name && p.version == version)
            }
            None => self
                .profiles
                .iter()
                .filter(|p| p.id == selector)
                .max_by_key(|p| p.version),
        }
    }

    /// Selectors a caller may use, for error messages.
    pub fn selectors(&self) -> Vec<String> {
        let mut names: Vec<String> = self.profiles.iter().map(|p| p.id.to_string()).collect();
        names.dedup();
        names.extend(
            self.profiles
                .iter()
                .map(|p| format!("{}@{}", p.id, p.version)),
        );
        names
    }
}
