railcurve_model_dsl::model! {
    component rails(ws: wheelset) {
        body rail { mass = 50 kg; dofs = [y]; moving_frame_forces = 0; }
        spring support between track and rail along y { k = 4e7 N/m; }
    }
    model m {
        body frame { mass = 100 kg; dofs = [y]; }
        use rails(ws = frame);
    }
}

fn main() {}
