railcurve_model_dsl::model! {
    use "no_such_components.rcm";
    model m {
        body b { mass = 1 kg; dofs = [y]; }
    }
}

fn main() {}
