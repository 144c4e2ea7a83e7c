//! Negation normal form and len(φ) (SKELETON).
use super::ast::Formula;

impl Formula {
    /// Negation normal form.
    pub fn nnf(&self) -> Formula {
        todo!("nnf")
    }

    /// `len(φ)` of the paper, in steps.
    pub fn horizon(&self) -> usize {
        todo!("len")
    }
}
