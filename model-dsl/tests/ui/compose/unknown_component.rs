railcurve_model_dsl::model! {
    component truck(car: body) {
        body frame { mass = 100 kg; dofs = [y]; }
        spring sy between car and frame along y { k = 1e5 N/m; }
    }
    model m {
        body car { mass = 1000 kg; dofs = [y]; }
        use truk[front](car = car);
    }
}

fn main() {}
