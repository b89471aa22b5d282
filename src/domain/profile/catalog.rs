//! The profiles a service instance knows, by name and version.

use super::{WeightingProfile, nominal_v1};

/// Profiles by name and version; `name` alone selects the latest version.
#[derive(Debug)]
pub struct ProfileCatalog {
    profiles: Vec<WeightingProfile>,
}

impl ProfileCatalog {
    /// The built-in profiles, computed now.
    pub fn built_in() -> Self {
        Self {
            profiles: vec![nominal_v1()],
        }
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
