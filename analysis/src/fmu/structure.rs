//! Structural dependencies of the FMU's unknowns on its knowns (states and inputs), read off
//! the compiler's expression DAG: which leaves `q_j`, `q̇_j`, `u_k` each force row, mass-matrix
//! row and contact-block argument reaches (through the arguments of the external blocks it
//! uses). The accelerations `M⁻¹ f` couple the rows of one connected block of `M`.

use railcurve_codegen::sym::{ExprId, Node};
use railcurve_codegen::Program;
use std::collections::{BTreeSet, HashMap};

/// A known an unknown may depend on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Known {
    /// Position `q_j`.
    Q(usize),
    /// Rate `q̇_j`.
    Qd(usize),
    /// Input `u_k`.
    U(usize),
}

/// The dependencies of the accelerations and of each contact block's inputs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Structure {
    /// Per DOF `i`: what `q̈_i` depends on.
    pub acceleration: Vec<BTreeSet<Known>>,
    /// Per external-block slot: what its inputs (hence every wheel output of it) depend on.
    pub slot: Vec<BTreeSet<Known>>,
}

struct Walker<'p> {
    program: &'p Program,
    memo: HashMap<u32, BTreeSet<Known>>,
}

impl Walker<'_> {
    /// Leaves reached from `root`, iteratively (the DAG can be deep).
    fn leaves(&mut self, root: ExprId) -> BTreeSet<Known> {
        let mut stack = vec![(root, false)];
        while let Some((id, expanded)) = stack.pop() {
            if self.memo.contains_key(&id.0) {
                continue;
            }
            let children = self.children(id);
            if !expanded {
                stack.push((id, true));
                for c in children {
                    if !self.memo.contains_key(&c.0) {
                        stack.push((c, false));
                    }
                }
                continue;
            }
            let mut set = BTreeSet::new();
            match self.program.arena.node(id) {
                Node::Q(j) => {
                    set.insert(Known::Q(*j as usize));
                }
                Node::Qd(j) => {
                    set.insert(Known::Qd(*j as usize));
                }
                Node::Input(k) => {
                    set.insert(Known::U(*k as usize));
                }
                _ => {}
            }
            for c in children {
                if let Some(s) = self.memo.get(&c.0) {
                    set.extend(s.iter().copied());
                }
            }
            self.memo.insert(id.0, set);
        }
        self.memo.get(&root.0).cloned().unwrap_or_default()
    }

    fn children(&self, id: ExprId) -> Vec<ExprId> {
        match self.program.arena.node(id) {
            Node::Add(t) | Node::Mul(t) => t.to_vec(),
            Node::Pow(a, _) | Node::Func(_, a) => vec![*a],
            Node::Select(c, a, b) => vec![*c, *a, *b],
            Node::Table { arg, .. } | Node::TableSlope { arg, .. } => vec![*arg],
            Node::Ext { call, .. } | Node::ExtJac { call, .. } => self
                .program
                .externals
                .get(*call as usize)
                .map(|c| c.args.clone())
                .unwrap_or_default(),
            _ => Vec::new(),
        }
    }
}

/// The structure of `program`.
pub fn structure(program: &Program) -> Structure {
    let n = program.n_dof();
    let mut w = Walker {
        program,
        memo: HashMap::new(),
    };
    let row_deps: Vec<BTreeSet<Known>> = (0..n)
        .map(|i| {
            let mut s = w.leaves(program.forces[i]);
            for j in 0..n {
                s.extend(w.leaves(program.mass[i * n + j]));
            }
            s
        })
        .collect();
    // Connected blocks of the structural pattern of M (M⁻¹ is full within a block).
    let mut block: Vec<usize> = (0..n).collect();
    fn root(b: &mut [usize], mut i: usize) -> usize {
        while b[i] != i {
            b[i] = b[b[i]];
            i = b[i];
        }
        i
    }
    for i in 0..n {
        for j in 0..n {
            if !program.arena.is_zero(program.mass[i * n + j]) {
                let (a, c) = (root(&mut block, i), root(&mut block, j));
                block[a] = c;
            }
        }
    }
    let acceleration = (0..n)
        .map(|i| {
            let bi = root(&mut block, i);
            let mut s = BTreeSet::new();
            for (k, deps) in row_deps.iter().enumerate() {
                if root(&mut block, k) == bi {
                    s.extend(deps.iter().copied());
                }
            }
            s
        })
        .collect();
    let slot = (0..program.n_slots)
        .map(|k| {
            let mut s = BTreeSet::new();
            if let Some(call) = program.externals.iter().find(|c| c.slot == k) {
                for a in &call.args {
                    s.extend(w.leaves(*a));
                }
            }
            s
        })
        .collect();
    Structure { acceleration, slot }
}
