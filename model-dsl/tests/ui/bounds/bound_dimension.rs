railcurve_model_dsl::model! {
    model m {
        param k = 800 N/m in [0 m, 1e9 N/m] "stiffness";
        body b { mass = 1 kg; dofs = [y]; }
        spring s between track and b along y { k = k; }
    }
}

fn main() {}
