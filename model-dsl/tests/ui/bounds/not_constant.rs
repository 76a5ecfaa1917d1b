railcurve_model_dsl::model! {
    model m {
        param l = 2 m;
        param h = 1 m in (0 m, l) "height below l";
        body b { mass = 1 kg; dofs = [y]; }
        spring s between track and b along y { k = 1 N/m; }
    }
}

fn main() {}
