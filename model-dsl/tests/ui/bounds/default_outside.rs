railcurve_model_dsl::model! {
    model m {
        param m_b = 2 kg in 0 kg < m_b <= 1 kg "mass";
        body b { mass = m_b; dofs = [y]; }
        spring s between track and b along y { k = 1 N/m; }
    }
}

fn main() {}
