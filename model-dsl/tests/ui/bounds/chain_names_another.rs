railcurve_model_dsl::model! {
    model m {
        param h = 1 m in 0 m < z <= 10 m "height";
        body b { mass = 1 kg; dofs = [y]; }
        spring s between track and b along y { k = 1 N/m; }
    }
}

fn main() {}
