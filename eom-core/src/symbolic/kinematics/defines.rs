//! `define(name = expr, …)`: named scalars, vectors and rotations of the coordinates, `t` and
//! the parameters, each using only the names before it, in scope everywhere after.

use super::{Mechanism, Role};
use crate::symbolic::front::Diagnostic;
use crate::symbolic::front::Spot;
use crate::symbolic::front::keys::Assignment;
use crate::symbolic::front::keyword as kw;
use crate::symbolic::lower::NameKind;
use crate::symbolic::sym::Func;

/// The function names of the language, which no definition may take.
fn is_function(name: &str) -> bool {
    Func::USER.iter().any(|&(_, n)| n == name)
        || ["sqrt", "powi", "powf", kw::DOT].contains(&name)
        || kw::KINEMATIC_FUNCTIONS.contains(&name)
}

/// Lowers every definition in order.
pub(crate) fn lower(m: &mut Mechanism, list: &[Assignment]) {
    let tree = m.tree;
    m.defines.later = list
        .iter()
        .map(|a| tree.str(a.name.text).to_string())
        .collect();
    for a in list {
        let name = tree.str(a.name.text).to_string();
        m.defines.later.remove(&name);
        let at = Spot::node(a.name.node);
        let clash = match m.names.get(&name).map(|n| n.kind) {
            Some(NameKind::Parameter) => Some("a parameter (a field of the struct)"),
            Some(NameKind::Coordinate { .. }) => Some("a coordinate"),
            Some(NameKind::Input) => Some("an input"),
            Some(NameKind::Time) => Some("time"),
            None if name == kw::PI => Some("the constant π"),
            None if is_function(&name) => Some("a function of the expression language"),
            None if m.defines.values.contains_key(&name) => Some("an earlier definition"),
            None => None,
        };
        if let Some(what) = clash {
            m.errors.push(Diagnostic::new(
                at,
                format!("`define({name} = ...)`: `{name}` is already the name of {what}; choose another name"),
            ));
            m.lower(a.value, Role::Position("a definition"));
            continue;
        }
        let value = m.lower(a.value, Role::Position("a definition"));
        m.defines.values.insert(name, value);
    }
}
