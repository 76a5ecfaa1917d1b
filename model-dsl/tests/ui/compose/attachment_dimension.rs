railcurve_model_dsl::model! {
    component truck(car: body, x_c: m) {
        body frame { x = x_c; mass = 100 kg; dofs = [y]; }
        spring sy between car @ (x_c, 0 m, 0 m) and frame along y { k = 1e5 N/m; }
    }
    model m {
        param l_s = 25 ft;
        body car { mass = 1000 kg; dofs = [y]; }
        use truck[front](car = car, x_c = 2 * l_s / 1 s);
    }
}

fn main() {}
