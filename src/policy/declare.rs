//! How a policy declares itself to the registry, once: its name, a one-line summary, and its
//! parameters (name, documentation, default, how a value is read and checked), from which the
//! registry lists it (`oprc policies --verbose`), refuses bad values and builds it.
//!
//! A policy writes its parameters with [`policy_params!`](crate::policy_params) and implements
//! [`NamedPolicy`]; the registry lists it as `PolicyEntry::of::<ItsType>()`.

use serde_json::Value;
use thiserror::Error;

use super::script::ScriptError;
use crate::world::decide::{PersistentPolicy, PolicyParams};

/// What a policy may know before the scenario starts, besides its first WorldView.
#[derive(Clone, Copy, Debug)]
pub struct PolicyContext {
    pub drones: u32,
    /// The scenario's seed; a policy draws from its own stream of it.
    pub seed: u64,
}

#[derive(Debug, Error, PartialEq)]
pub enum PolicyError {
    #[error("unknown policy '{name}' (known policies: {known}; `oprc policies` describes them)")]
    UnknownPolicy { name: String, known: String },
    #[error("policy '{policy}' has no parameter '{param}' (its parameters: {known})")]
    UnknownParam {
        policy: String,
        param: String,
        known: String,
    },
    #[error("policy '{policy}' parameter '{param}' must be {expected}, not {got}")]
    BadParam {
        policy: String,
        param: String,
        expected: String,
        got: String,
    },
    #[error(
        "policy 'script' needs its commands: give --script \"1:Ascend 1:NE 1:Descend\" or --script-file FILE"
    )]
    MissingScript,
    #[error("policy 'script': {0}")]
    Script(#[from] ScriptError),
    #[error("external policy '{command}': {why}")]
    External { command: String, why: String },
}

/// One parameter a policy accepts, as `oprc policies --verbose` and error messages show it.
#[derive(Clone, Copy, Debug)]
pub struct ParamDoc {
    pub name: &'static str,
    /// The default as shown (the value itself, or what stands for it).
    pub default: &'static str,
    pub doc: &'static str,
}

/// A type a parameter can have: how a JSON value is read as one. The error is what the value
/// must be, as in "must be {expected}, not {got}".
pub trait ParamValue: Sized {
    fn from_value(value: &Value) -> Result<Self, &'static str>;
}

impl ParamValue for u64 {
    fn from_value(value: &Value) -> Result<u64, &'static str> {
        value.as_u64().ok_or("a non-negative integer")
    }
}

impl ParamValue for u32 {
    fn from_value(value: &Value) -> Result<u32, &'static str> {
        u32::try_from(u64::from_value(value)?).map_err(|_| "at most 4294967295")
    }
}

impl ParamValue for usize {
    fn from_value(value: &Value) -> Result<usize, &'static str> {
        Ok(u32::from_value(value)? as usize)
    }
}

impl ParamValue for f64 {
    fn from_value(value: &Value) -> Result<f64, &'static str> {
        value.as_f64().ok_or("a number")
    }
}

impl ParamValue for bool {
    fn from_value(value: &Value) -> Result<bool, &'static str> {
        value.as_bool().ok_or("true or false")
    }
}

impl ParamValue for String {
    fn from_value(value: &Value) -> Result<String, &'static str> {
        value.as_str().map(str::to_string).ok_or("a string")
    }
}

/// A parameter whose absence means something of its own (the default is `None`).
impl<T: ParamValue> ParamValue for Option<T> {
    fn from_value(value: &Value) -> Result<Option<T>, &'static str> {
        T::from_value(value).map(Some)
    }
}

/// A policy's parameters as one typed value (written with
/// [`policy_params!`](crate::policy_params)).
pub trait ParamSet: Sized {
    /// Every parameter, in the order `oprc policies --verbose` lists them.
    const DOCS: &'static [ParamDoc];
    /// The defaults overridden by `values`, each read and checked; a name not in
    /// [`ParamSet::DOCS`] is refused.
    fn read(policy: &str, values: &PolicyParams) -> Result<Self, PolicyError>;
}

/// A policy without parameters.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoParams;

impl ParamSet for NoParams {
    const DOCS: &'static [ParamDoc] = &[];
    fn read(policy: &str, values: &PolicyParams) -> Result<NoParams, PolicyError> {
        refuse_unknown(policy, Self::DOCS, values)?;
        Ok(NoParams)
    }
}

/// Refuses a parameter name that `docs` does not list.
pub fn refuse_unknown(
    policy: &str,
    docs: &[ParamDoc],
    values: &PolicyParams,
) -> Result<(), PolicyError> {
    match values.keys().find(|k| !docs.iter().any(|d| d.name == *k)) {
        None => Ok(()),
        Some(unknown) => {
            let known: Vec<&str> = docs.iter().map(|d| d.name).collect();
            Err(PolicyError::UnknownParam {
                policy: policy.to_string(),
                param: unknown.clone(),
                known: if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                },
            })
        }
    }
}

/// Reads parameter `name` from `values` when it is there, checked by `check`.
pub fn read_param<T: ParamValue>(
    policy: &str,
    name: &str,
    values: &PolicyParams,
    check: impl Fn(&T) -> Result<(), &'static str>,
) -> Result<Option<T>, PolicyError> {
    let Some(value) = values.get(name) else {
        return Ok(None);
    };
    T::from_value(value)
        .and_then(|v| check(&v).map(|()| v))
        .map(Some)
        .map_err(|expected| PolicyError::BadParam {
            policy: policy.to_string(),
            param: name.to_string(),
            expected: expected.to_string(),
            got: value.to_string(),
        })
}

/// A policy the registry can build by name: the one declaration of its name, summary and
/// parameters, and how it is built from them.
pub trait NamedPolicy: PersistentPolicy + Sized + 'static {
    /// The name `--policy` takes.
    const NAME: &'static str;
    /// One line for `oprc policies`.
    const SUMMARY: &'static str;
    /// Its parameters ([`NoParams`] for none).
    type Params: ParamSet;
    /// The policy for one scenario (or one persistent sequence).
    fn build(params: Self::Params, ctx: &PolicyContext) -> Result<Self, PolicyError>;
}

/// Declares a policy's parameters once: a struct with one documented field per parameter,
/// its `Default`, and its [`ParamSet`] (the docs `oprc policies --verbose` lists, reading and
/// checking values). Each field is `name: Type = default`, then optionally `shown "text"` (the
/// default as listed, when not the expression itself) and `check FN` (a
/// `fn(&Type) -> Result<(), &'static str>` that says what the value must be), then `;` and the
/// documentation.
///
/// ```
/// use oprc::policy::{ParamSet, PolicyParams};
/// oprc::policy_params! {
///     /// What a patrol policy can be told.
///     pub struct PatrolParams {
///         laps: u32 = 2; "how many times the drones fly their loop",
///         speed: f64 = 1.0, check positive; "a share of full speed",
///     }
/// }
/// fn positive(v: &f64) -> Result<(), &'static str> {
///     if *v > 0.0 { Ok(()) } else { Err("a positive number") }
/// }
/// let mut values = PolicyParams::new();
/// values.insert("laps".into(), 3.into());
/// let p = PatrolParams::read("patrol", &values).unwrap();
/// assert_eq!((p.laps, p.speed), (3, 1.0));
/// assert_eq!(PatrolParams::DOCS[1].default, "1.0");
/// values.insert("speed".into(), (-1.0).into());
/// assert!(PatrolParams::read("patrol", &values).is_err());
/// ```
#[macro_export]
macro_rules! policy_params {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $(
                $field:ident : $ty:ty = $default:expr
                $(, shown $shown:literal)?
                $(, check $check:expr)?
                ; $doc:expr
            ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        // A parameter's documentation is also what `oprc policies --verbose` prints, where
        // brackets are plain text.
        #[allow(rustdoc::broken_intra_doc_links)]
        #[derive(Clone, Debug, PartialEq)]
        $vis struct $name {
            $( #[doc = $doc] pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> $name {
                $name { $( $field: $default, )* }
            }
        }

        impl $crate::policy::ParamSet for $name {
            const DOCS: &'static [$crate::policy::ParamDoc] = &[
                $( $crate::policy::ParamDoc {
                    name: stringify!($field),
                    default: $crate::policy_params!(@shown $($shown)? ; $default),
                    doc: $doc,
                }, )*
            ];

            fn read(
                policy: &str,
                values: &$crate::policy::PolicyParams,
            ) -> Result<$name, $crate::policy::PolicyError> {
                $crate::policy::refuse_unknown(policy, Self::DOCS, values)?;
                let defaults = $name::default();
                Ok($name {
                    $( $field: $crate::policy::read_param::<$ty>(
                        policy,
                        stringify!($field),
                        values,
                        $crate::policy_params!(@check $($check)?),
                    )?
                    .unwrap_or(defaults.$field), )*
                })
            }
        }
    };
    (@shown $shown:literal ; $default:expr) => { $shown };
    (@shown ; $default:expr) => { stringify!($default) };
    (@check $check:expr) => { $check };
    (@check) => { |_| Ok(()) };
}

/// Reads `key=value` as a parameter: the value is JSON when it parses as JSON (`3`, `true`,
/// `"x"`), otherwise the plain string.
pub fn parse_param(text: &str) -> Option<(String, Value)> {
    let (key, value) = text.split_once('=')?;
    let key = key.trim();
    if key.is_empty() {
        return None;
    }
    let value = serde_json::from_str(value).unwrap_or_else(|_| Value::String(value.to_string()));
    Some((key.to_string(), value))
}
