railcurve_model_dsl::model! {
    model m {
        param c = 4 N*s/m in (5 N*s/m, 1 N*s/m) "damping";
        body b { mass = 1 kg; dofs = [y]; }
        spring s between track and b along y { k = 1 N/m; c = c; }
    }
}

fn main() {}
