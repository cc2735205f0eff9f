//! Compiling a message definition into a [`super::Plan`]: the nested messages inlined into one
//! flat list of operations, each wanted leaf given its slot (and its group when it sits inside
//! a repeated field of messages), the smallest encoding of each repeated element reckoned (the
//! decoder checks counts against it).

use super::super::msg::{Arity, BaseType, Definitions, Field, MsgDef, Primitive};
use super::ops::{Count, Op};
use super::{Plan, MAX_DEPTH, MAX_OPS};
use crate::error::{Error, Result};

/// A plan being compiled.
struct Compiler<'d> {
    defs: &'d Definitions,
    nums: &'d [&'d str],
    strs: &'d [&'d str],
    ops: Vec<Op>,
    paths: Vec<String>,
    num_groups: Vec<Option<usize>>,
    str_groups: Vec<Option<usize>>,
    num_found: Vec<bool>,
    str_found: Vec<bool>,
    /// Slots in the order they were found: (numeric?, slot).
    assigned: Vec<(bool, usize)>,
    groups: usize,
}

/// Compiles the top-level type of `defs` for the leaves `nums` and `strs` (see [`Plan::compile`]).
pub(super) fn compile(defs: &Definitions, nums: &[&str], strs: &[&str]) -> Result<Plan> {
    let mut c = Compiler {
        defs,
        nums,
        strs,
        ops: Vec::new(),
        paths: Vec::new(),
        num_groups: vec![None; nums.len()],
        str_groups: vec![None; strs.len()],
        num_found: vec![false; nums.len()],
        str_found: vec![false; strs.len()],
        assigned: Vec::new(),
        groups: 0,
    };
    c.message(defs.root(), "", "", 0)?;
    let fields = || defs.root().fields.iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", ");
    for (want, kind, found) in nums
        .iter()
        .zip(&c.num_found)
        .map(|(w, f)| (w, "numeric", f))
        .chain(strs.iter().zip(&c.str_found).map(|(w, f)| (w, "string", f)))
    {
        if !found {
            return Err(Error::Ros2Schema {
                type_name: defs.root_name().to_string(),
                reason: format!("no {kind} field `{want}` (its fields: {})", fields()),
            });
        }
    }
    Ok(Plan {
        type_name: defs.root_name().to_string(),
        ops: c.ops,
        paths: c.paths,
        num_groups: c.num_groups,
        str_groups: c.str_groups,
        groups: c.groups,
    })
}

impl Compiler<'_> {
    fn schema_error(&self, reason: String) -> Error {
        Error::Ros2Schema { type_name: self.defs.root_name().to_string(), reason }
    }

    fn path(&mut self, shown: &str) -> Result<u32> {
        if self.paths.len() >= MAX_OPS {
            return Err(
                self.schema_error(format!("more than {MAX_OPS} fields once nested messages are expanded"))
            );
        }
        self.paths.push(shown.to_string());
        Ok((self.paths.len() - 1) as u32)
    }

    /// Emits the fields of `def`; returns its smallest encoding \[bytes\].
    fn message(&mut self, def: &MsgDef, key: &str, shown: &str, depth: usize) -> Result<u64> {
        if depth > MAX_DEPTH {
            return Err(self.schema_error(format!("messages nested more than {MAX_DEPTH} deep at `{shown}`")));
        }
        if def.fields.is_empty() {
            // rosidl gives an empty message one `uint8 structure_needs_at_least_one_member`.
            let path = self.path(&join(shown, "structure_needs_at_least_one_member"))?;
            self.ops.push(Op::Prim { prim: Primitive::Uint8, slot: None, path });
            return Ok(1);
        }
        let mut min = 0u64;
        for f in &def.fields {
            let size = self.field(def, f, &join(key, &f.name), &join(shown, &f.name), depth)?;
            min = min.saturating_add(size);
        }
        Ok(min)
    }

    /// Emits one field; returns its smallest encoding \[bytes\].
    fn field(&mut self, owner: &MsgDef, f: &Field, key: &str, shown: &str, depth: usize) -> Result<u64> {
        let num = self.nums.iter().position(|w| *w == key);
        let string = self.strs.iter().position(|w| *w == key);
        let wanted = num.is_some() || string.is_some();
        let ty_name = type_label(f);
        let count = match f.ty.arity {
            Arity::Single => None,
            Arity::Array(n) => Some(Count::Fixed(n)),
            Arity::Sequence | Arity::BoundedSequence(_) => Some(Count::Read),
        };
        let mismatch = |this: &Self, what: &str| {
            this.schema_error(format!("`{key}` (line {} of {}) is {ty_name}, not {what}", f.line, owner.name))
        };
        match (&f.ty.base, count) {
            (BaseType::Primitive(prim), None) => {
                if string.is_some() {
                    return Err(mismatch(self, "a string"));
                }
                let path = self.path(shown)?;
                let slot = num.map(|s| self.assign(true, s));
                self.ops.push(Op::Prim { prim: *prim, slot, path });
                Ok(prim.size() as u64)
            }
            (BaseType::String { .. }, None) => {
                if num.is_some() {
                    return Err(mismatch(self, "a number"));
                }
                let path = self.path(shown)?;
                let slot = string.map(|s| self.assign(false, s));
                self.ops.push(Op::Str { slot, path });
                Ok(4)
            }
            (BaseType::WString { .. }, _) => Err(self.schema_error(format!(
                "`{key}` (line {} of {}) is a wstring, which is not supported: its CDR layout \
                 depends on the ROS middleware",
                f.line, owner.name
            ))),
            (BaseType::Primitive(_) | BaseType::String { .. }, Some(count)) => {
                if wanted {
                    return Err(mismatch(self, "a single field"));
                }
                let path = self.path(shown)?;
                let (op, elem) = match f.ty.base {
                    BaseType::Primitive(prim) => (Op::Prims { prim, count, path }, prim.size() as u64),
                    _ => (Op::Strs { count, path }, 4),
                };
                self.ops.push(op);
                Ok(match count {
                    Count::Fixed(n) => elem.saturating_mul(u64::from(n)),
                    Count::Read => 4,
                })
            }
            (BaseType::Message(name), count) => {
                if wanted {
                    return Err(mismatch(self, "a single numeric or string field"));
                }
                let Some(sub) = self.defs.get(name) else {
                    return Err(self.schema_error(format!("unknown type `{name}` of `{key}`")));
                };
                let Some(count) = count else {
                    return self.message(sub, key, shown, depth + 1);
                };
                let path = self.path(shown)?;
                let at = self.ops.len();
                self.ops.push(Op::Repeat { count, body: 0, min_size: 1, group: None, path });
                let before = self.assigned.len();
                let elem = self.message(sub, key, &format!("{shown}[]"), depth + 1)?.max(1);
                let body = (self.ops.len() - at - 1) as u32;
                let group = if self.assigned.len() > before {
                    let g = self.groups;
                    self.groups += 1;
                    for &(is_num, slot) in self.assigned.get(before..).unwrap_or(&[]) {
                        let groups = if is_num { &mut self.num_groups } else { &mut self.str_groups };
                        if let Some(x @ None) = groups.get_mut(slot) {
                            *x = Some(g);
                        }
                    }
                    Some(g as u32)
                } else {
                    None
                };
                if let Some(op) = self.ops.get_mut(at) {
                    *op = Op::Repeat { count, body, min_size: elem, group, path };
                }
                Ok(match count {
                    Count::Fixed(n) => elem.saturating_mul(u64::from(n)),
                    Count::Read => 4,
                })
            }
        }
    }

    fn assign(&mut self, is_num: bool, slot: usize) -> u32 {
        let found = if is_num { &mut self.num_found } else { &mut self.str_found };
        if let Some(x) = found.get_mut(slot) {
            *x = true;
        }
        self.assigned.push((is_num, slot));
        slot as u32
    }
}

/// `prefix.name`, or `name` at the top.
fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

/// A field's type as text, for errors: `a float64`, `a string`, `an array of float64`.
fn type_label(f: &Field) -> String {
    let base = match &f.ty.base {
        BaseType::Primitive(p) => p.name().to_string(),
        BaseType::String { .. } => "string".to_string(),
        BaseType::WString { .. } => "wstring".to_string(),
        BaseType::Message(m) => format!("message {m}"),
    };
    match f.ty.arity {
        Arity::Single => format!("a {base}"),
        Arity::Array(n) => format!("an array of {n} {base}"),
        Arity::Sequence | Arity::BoundedSequence(_) => format!("a sequence of {base}"),
    }
}
