//! The catalogues: profiles, buildings, vehicle presets.

pub mod buildings;
pub mod profile_dto;
pub mod profiles;
pub mod vehicles;
