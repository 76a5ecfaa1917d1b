railcurve_model_dsl::model! {
    component truck(frame: body) {
        body frame { mass = 100 kg; dofs = [y]; }
    }
    model m {
        body car { mass = 1000 kg; dofs = [y]; }
        use truck[front](frame = car);
    }
}

fn main() {}
