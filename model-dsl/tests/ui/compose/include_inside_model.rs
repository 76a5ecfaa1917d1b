railcurve_model_dsl::model! {
    model m {
        use "trucks.rcm";
        body car { mass = 1000 kg; dofs = [y]; }
    }
}

fn main() {}
