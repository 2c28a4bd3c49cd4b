//! What each pixel of a view shows: the combined light, one of its terms, the albedo, the
//! illuminance in false colour, or the parts' roles (`shaders/scene.wgsl` switches on
//! [`Layer::index`]).

use crate::named::Named;

/// What each pixel shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Layer {
    /// albedo · (sky + (E_sun + E_bounce)/π).
    #[default]
    Combined,
    /// The albedo alone (display values).
    Albedo,
    /// albedo · the sky term alone: the bake's sky layer relit by the transfer on receivers
    /// where a bake is in, else Σ T_i L_i (PRT).
    Prt,
    /// albedo · E_sun/π: the sun alone.
    Sun,
    /// albedo · E_bounce/π: the bounce lightmap alone.
    Bounce,
    /// Illuminance on the surface, lux, false colour on a log scale.
    FalseColour,
    /// Occluders (blue) and receivers (orange).
    Roles,
}

crate::named_enum!(Layer {
    Combined => "combined", "albedo · (sky + (E_sun + E_bounce)/π)";
    Albedo => "albedo", "The albedo alone (display values)";
    Prt => "prt", "albedo · sky: the sky light alone (baked sky layer relit by PRT, else Σ T_i L_i)";
    Sun => "sun", "albedo · E_sun/π: the sun alone";
    Bounce => "bounce", "albedo · E_bounce/π: the bounce lightmap alone";
    FalseColour => "false-colour", "Illuminance on the surface, lux, false colour on a log scale";
    Roles => "roles", "Occluders (blue) and receivers (orange)";
});

impl Layer {
    /// Index the shader switches on.
    pub fn index(self) -> u32 {
        <Layer as Named>::ALL
            .iter()
            .position(|l| *l == self)
            .unwrap_or(0) as u32
    }

    /// Whether the layer writes display values (not exposed radiance): tone mapping is skipped.
    pub fn is_display(self) -> bool {
        matches!(self, Layer::Albedo | Layer::FalseColour | Layer::Roles)
    }

    /// Name in menus.
    pub fn label(self) -> &'static str {
        match self {
            Layer::Combined => "combined",
            Layer::Albedo => "albedo",
            Layer::Prt => "sky only",
            Layer::Sun => "sun only",
            Layer::Bounce => "bounce only",
            Layer::FalseColour => "illuminance (lux)",
            Layer::Roles => "roles",
        }
    }
}
