railcurve_model_dsl::model! {
    component truck(car: body) {
        body frame { mass = 100 kg; dofs = [y]; }
        use axle[lead](frame = frame);
    }
    component axle(frame: body) {
        use truck[again](car = frame);
    }
    model m {
        body car { mass = 1000 kg; dofs = [y]; }
        use truck[front](car = car);
    }
}

fn main() {}
