//! 3D scenes (`haptimap.scene3d`): a table and objects for `haptimap scan`.

pub mod solid;

pub use solid::Solid3d;
