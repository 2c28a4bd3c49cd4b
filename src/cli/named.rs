//! The library's option enums as clap values: `clap::ValueEnum` for each type that has
//! [`crate::named::Named`] names, built from those names and helps, so `--help` lists the
//! possible values with their help and a bad value's error names the flag, the value and the
//! choices, while the library's types know no argument parser.

use clap::builder::PossibleValue;

use crate::named::Named;

/// A [`Named`] value as clap shows it: its name, with its help where `help` is set.
pub fn possible_value<T: Named>(value: T, help: bool) -> PossibleValue {
    let p = PossibleValue::new(value.name());
    if help { p.help(value.help()) } else { p }
}

macro_rules! value_enum {
    ($($t:ty),+ $(,)?) => {$(
        impl clap::ValueEnum for $t {
            fn value_variants<'a>() -> &'a [Self] {
                <$t as Named>::ALL
            }
            fn to_possible_value(&self) -> Option<PossibleValue> {
                Some(possible_value(*self, true))
            }
        }
    )+};
}

value_enum!(
    crate::accel::AccelKind,
    crate::hdr::merge::Weighting,
    crate::offset::OffsetMode,
    crate::prt::TransferKind,
    crate::sky::probe::ProbeQuality,
    crate::sky::render::DiscMode,
    crate::studio::renderer::Layer,
    crate::sun::position::Algorithm,
    crate::time::Fold,
    crate::frame::EngineFrame,
    crate::studio::daylapse::LapseExposure,
    crate::studio::settings::SkyTerm,
);

/// `velum tradeoff --stage`: one of the library's [`crate::tradeoff::Stage`]s, or all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StageChoice {
    /// One stage.
    One(crate::tradeoff::Stage),
    /// Every stage, in [`crate::tradeoff::Stage::ALL`]'s order.
    All,
}

impl StageChoice {
    /// The stages chosen.
    pub fn stages(self) -> Vec<crate::tradeoff::Stage> {
        match self {
            StageChoice::One(s) => vec![s],
            StageChoice::All => crate::tradeoff::Stage::ALL.to_vec(),
        }
    }
}

impl clap::ValueEnum for StageChoice {
    fn value_variants<'a>() -> &'a [Self] {
        static CHOICES: std::sync::OnceLock<Vec<StageChoice>> = std::sync::OnceLock::new();
        CHOICES.get_or_init(|| {
            let stages = crate::tradeoff::Stage::ALL.iter().copied();
            stages
                .map(StageChoice::One)
                .chain([StageChoice::All])
                .collect()
        })
    }
    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(match self {
            StageChoice::One(s) => possible_value(*s, false),
            StageChoice::All => PossibleValue::new("all"),
        })
    }
}
