//! Scheduling for evaluation and emission: topological order of the nodes an output set needs,
//! use counts (common-subexpression elimination: a node used more than once is computed once),
//! and the external calls to make.
//!
//! The DAG is hash-consed, so equal sub-expressions are already one node; CSE here is only the
//! decision of what to bind to a temporary.

use crate::program::ExtCall;
use crate::sym::{Arena, ExprId, Node};
use std::collections::{HashMap, HashSet};

/// An evaluation schedule for a set of outputs.
#[derive(Debug, Clone)]
pub struct Schedule {
    /// Nodes in dependency order (every node after its children and after the arguments of the
    /// external calls it reads).
    pub order: Vec<ExprId>,
    /// Number of parents of each scheduled node within the schedule (outputs that are not
    /// leaves count once more).
    pub uses: HashMap<ExprId, u32>,
    /// External calls needed, in the order they become available.
    pub calls: Vec<usize>,
    /// Calls whose Jacobian is needed.
    pub jac_calls: Vec<usize>,
    /// The outputs.
    pub outputs: Vec<ExprId>,
}

fn deps(a: &Arena, ext: &[ExtCall], id: ExprId) -> Vec<ExprId> {
    match a.node(id) {
        Node::Ext { call, .. } | Node::ExtJac { call, .. } => ext[*call as usize].args.clone(),
        _ => a.children(id),
    }
}

impl Schedule {
    /// Build the schedule of `outputs`.
    pub fn new(a: &Arena, ext: &[ExtCall], outputs: &[ExprId]) -> Schedule {
        let mut order = Vec::new();
        // Per node: 0 unseen, 1 on the stack, 2 scheduled (a vector, not a map: a large model's
        // dense matrices repeat the zero node `n²` times, and each repeat costs one read).
        let mut state = vec![0u8; a.len()];
        let mut stack: Vec<(ExprId, bool)> = Vec::new();
        for &o in outputs {
            if state[o.0 as usize] != 0 {
                continue;
            }
            // Iterative post-order DFS.
            stack.push((o, false));
            while let Some((id, expanded)) = stack.pop() {
                let k = id.0 as usize;
                if expanded {
                    if state[k] == 1 {
                        state[k] = 2;
                        order.push(id);
                    }
                    continue;
                }
                if state[k] != 0 {
                    continue;
                }
                state[k] = 1;
                stack.push((id, true));
                for c in deps(a, ext, id).into_iter().rev() {
                    if state[c.0 as usize] == 0 {
                        stack.push((c, false));
                    }
                }
            }
        }
        let mut uses: HashMap<ExprId, u32> = HashMap::new();
        for &id in &order {
            for c in a.children(id) {
                *uses.entry(c).or_default() += 1;
            }
        }
        // Outputs count once more; leaves are never shared (`is_shared`), so the repeated
        // leaf outputs (the zeros of sparse matrices) are not counted.
        for &o in outputs {
            if !is_leaf(a.node(o)) {
                *uses.entry(o).or_default() += 1;
            }
        }
        let mut calls = Vec::new();
        let mut jac_calls = Vec::new();
        // Sets beside the lists, so that a model with many contacts stays linear.
        let (mut in_calls, mut in_jac) = (HashSet::new(), HashSet::new());
        for &id in &order {
            match a.node(id) {
                Node::Ext { call, .. } if in_calls.insert(*call) => {
                    calls.push(*call as usize);
                }
                Node::ExtJac { call, .. } => {
                    if in_calls.insert(*call) {
                        calls.push(*call as usize);
                    }
                    if in_jac.insert(*call) {
                        jac_calls.push(*call as usize);
                    }
                }
                _ => {}
            }
        }
        Schedule {
            order,
            uses,
            calls,
            jac_calls,
            outputs: outputs.to_vec(),
        }
    }

    /// Nodes that get their own temporary when CSE is on: non-leaf nodes used more than once.
    pub fn is_shared(&self, a: &Arena, id: ExprId) -> bool {
        !is_leaf(a.node(id)) && self.uses.get(&id).copied().unwrap_or(0) > 1
    }

    /// Number of temporaries CSE binds.
    pub fn n_temporaries(&self, a: &Arena) -> usize {
        self.order
            .iter()
            .filter(|&&id| self.is_shared(a, id))
            .count()
    }
}

/// Leaves are emitted inline.
pub fn is_leaf(n: &Node) -> bool {
    matches!(
        n,
        Node::Const(_)
            | Node::Param(_)
            | Node::Input(_)
            | Node::Q(_)
            | Node::Qd(_)
            | Node::Ext { .. }
            | Node::ExtJac { .. }
    )
}
