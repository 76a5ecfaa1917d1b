railcurve_model_dsl::model! {
    component truck(car: body) {
        body frame { mass = 100 kg; dofs = [y]; }
    }
    component truck(car: body) {
        body frame { mass = 200 kg; dofs = [y]; }
    }
    model m {
        body car { mass = 1000 kg; dofs = [y]; }
        use truck[front](car = car);
    }
}

fn main() {}
