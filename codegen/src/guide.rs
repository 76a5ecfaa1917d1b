//! A worked, doc-tested example for each DSL construct. The grammar reference is `docs/dsl.md`;
//! every example here is compiled by the doc tests, so the reference cannot drift from the
//! compiler.
//!
//! # Parameters with units, and dimension checks
//!
//! Values are converted to SI once; `lbf/ft` is a stiffness:
//!
//! ```
//! let p = railcurve_codegen::compile_str(r#"
//!     model m {
//!         param k_px = 5e5 lbf/ft "primary longitudinal stiffness";
//!         param r0: m "no default: the deck supplies it";
//!         body b { mass = 1500 kg; dofs = [y]; }
//!         spring s between track and b along y { k = k_px; }
//!     }"#, "m.rcm").unwrap();
//! let k = &p.params[0];
//! assert!((k.default.unwrap() - 5e5 * 4.4482216152605 / 0.3048).abs() < 1e-6);
//! assert_eq!(p.params[1].default, None);
//! ```
//!
//! Mixing dimensions is an error at the offending token:
//!
//! ```
//! let e = railcurve_codegen::compile_str(r#"
//!     model m {
//!         body b { x = 1 m + 2 s; mass = 1 kg; dofs = [y]; }
//!         spring s between track and b along y { k = 1 N/m; }
//!     }"#, "m.rcm").unwrap_err();
//! assert!(e.to_string().contains("m.rcm:3:"), "{e}");
//! assert!(e.to_string().contains("cannot add m (length) and s (time)"));
//! ```
//!
//! # Bodies in their own track frames
//!
//! A body at `x` along the vehicle is described in the track frame at its own position; the
//! compiler adds the moving-frame terms, here the unbalanced lateral force `m (V²κ cos φ − g sin φ)`:
//!
//! ```
//! let p = railcurve_codegen::compile_str(r#"
//!     model m {
//!         body b { x = 2 m; mass = 10 kg; dofs = [y]; }
//!         spring s between track and b along y { k = 1 N/m; }
//!     }"#, "m.rcm").unwrap();
//! let f = p.show(p.forces[0]);
//! assert!(f.contains("kappa(b)*V^2*cos(cant(b))"), "{f}");
//! ```
//!
//! # Springs between attachment points, and the relative frames
//!
//! A longitudinal spring between a frame and a wheelset a distance `a` ahead sees the relative
//! yaw of their track frames, `−κ a` (`docs/formulation.md`), even with both bodies at rest in
//! their own frames:
//!
//! ```
//! let p = railcurve_codegen::compile_str(r#"
//!     model m {
//!         param a = 1.25 m;
//!         body frame { mass = 2000 kg; inertia_yaw = 1000 kg*m^2; dofs = [yaw]; }
//!         wheelset ws { x = a; mass = 1500 kg; inertia_yaw = 700 kg*m^2; dofs = [yaw]; }
//!         spring px between frame @ (a, 1 m, 0 m) and ws @ (0 m, 1 m, 0 m) along x { k = 1e6 N/m; }
//!     }"#, "m.rcm").unwrap();
//! // The steady residual of the frame's yaw contains the curvature through the frames' relation.
//! let r = p.show(p.steady[0]);
//! assert!(r.contains("kappa(frame)") && r.contains("kappa(ws)"), "{r}");
//! ```
//!
//! # Constitutive laws: linear, bump stop, table, friction
//!
//! ```
//! let p = railcurve_codegen::compile_str(r#"
//!     model m {
//!         body b { mass = 1 kg; inertia_yaw = 1 kg*m^2; dofs = [y, yaw]; }
//!         spring lat between track and b along y {
//!             k = 1e5 N/m; c = 1e3 N*s/m;
//!             bumpstop(clearance = 25 mm, k = 2e6 N/m);
//!             table(x = [-65 mm, 0 mm, 65 mm], f = [-230 kN, 0 kN, 230 kN]);
//!         }
//!         spring yaw between track and b about z { friction(limit = 6 kN*m, k = 1e6 N*m/rad); }
//!     }"#, "m.rcm").unwrap();
//! assert_eq!(p.n_dof(), 2);
//! ```
//!
//! # Generalised elements and forces
//!
//! A deflection may be any expression of DOFs and inputs (interaxle shear, steering linkages):
//!
//! ```
//! let p = railcurve_codegen::compile_str(r#"
//!     model m {
//!         param gain = 0.14;
//!         body f { mass = 1 kg; inertia_yaw = 1 kg*m^2; dofs = [yaw]; }
//!         body w { mass = 1 kg; inertia_yaw = 1 kg*m^2; dofs = [yaw]; }
//!         element steer { deflection = w.yaw - f.yaw - gain * kappa(f) * 7 m; k = 1e6 N*m/rad; }
//!         force torque on w.yaw = 100 N*m;
//!     }"#, "m.rcm").unwrap();
//! assert_eq!(p.pattern(&p.dfdq).len(), 4);
//! ```
//!
//! # Contacts on wheelsets (external blocks)
//!
//! ```
//! let p = railcurve_codegen::compile_str(r#"
//!     model m {
//!         wheelset ws { mass = 1500 kg; inertia_yaw = 700 kg*m^2; inertia_pitch = 120 kg*m^2;
//!                       spin = V / 0.46 m; dofs = [y, yaw, spin]; }
//!         contact wr on ws { profile = "main"; load_left = 55 kN; load_right = 55 kN; }
//!     }"#, "m.rcm").unwrap();
//! assert_eq!(p.n_slots, 1);
//! assert_eq!(p.externals[0].args.len(), 13);
//! ```
//!
//! # Replication and mirrored pairs
//!
//! ```
//! let p = railcurve_codegen::compile_str(r#"
//!     model m {
//!         param a = 1.25 m;
//!         body frame { mass = 2000 kg; inertia_yaw = 1000 kg*m^2; dofs = [y, yaw]; }
//!         for ax in [lead = 1, trail = -1] {
//!             wheelset ws[ax] { x = ax * a; mass = 1500 kg; inertia_yaw = 700 kg*m^2; dofs = [y, yaw]; }
//!             for side in [left = 1, right = -1] {
//!                 spring px[ax, side] between frame @ (ax * a, side * 1 m, 0 m) and ws[ax] @ (0 m, side * 1 m, 0 m) along x { k = 1e6 N/m; }
//!             }
//!         }
//!     }"#, "m.rcm").unwrap();
//! let names: Vec<&str> = p.dofs.iter().map(|d| d.name.as_str()).collect();
//! assert_eq!(names, ["frame.y", "frame.yaw", "ws[lead].y", "ws[lead].yaw", "ws[trail].y", "ws[trail].yaw"]);
//! ```
//!
//! # Components: instances with labels, attachments and shared parameters
//!
//! Each instance's names get its labels first; the attachment `car` is the model's body, `x_c`
//! the bound expression; the parameter `m_f` is declared once for both trucks; the indexed input
//! `irr[ax]` becomes `irr_front_lead`, ...:
//!
//! ```
//! let p = railcurve_codegen::compile_str(r#"
//!     component truck(car: body, x_c: m) {
//!         param m_f = 2500 kg "truck frame mass";
//!         body frame { x = x_c; mass = m_f; dofs = [y]; }
//!         spring sy between car @ (x_c, 0 m, 0 m) and frame along y { k = 3e5 N/m; }
//!         for ax in [lead = 1, trail = -1] {
//!             input irr[ax]: m "irregularity at this axle";
//!             wheelset ws[ax] { x = x_c + ax * 1.25 m; mass = 1500 kg; dofs = [y]; }
//!             spring py[ax] between frame @ (ax * 1.25 m, 0 m, 0 m) and ws[ax] along y { k = 1e6 N/m; }
//!             element rail[ax] { deflection = ws[ax].y - irr[ax]; k = 1e7 N/m; }
//!         }
//!     }
//!     model vehicle {
//!         param l_s = 7.5 m;
//!         body car { mass = 30000 kg; dofs = [y]; }
//!         for t in [front = 1, rear = -1] {
//!             use truck[t](car = car, x_c = t * l_s);
//!         }
//!     }"#, "vehicle.rcm").unwrap();
//! let bodies: Vec<&str> = p.bodies.iter().map(|b| b.name.as_str()).collect();
//! assert_eq!(bodies, ["car", "frame[front]", "ws[front, lead]", "ws[front, trail]",
//!                     "frame[rear]", "ws[rear, lead]", "ws[rear, trail]"]);
//! let params: Vec<&str> = p.params.iter().map(|q| q.name.as_str()).collect();
//! assert_eq!(params, ["l_s", "m_f"]);
//! let inputs = p.inputs.iter().filter_map(|i| match i {
//!     railcurve_codegen::program::InputKind::User { name, rate: false, .. } => Some(name.as_str()),
//!     _ => None,
//! });
//! assert_eq!(inputs.collect::<Vec<_>>(),
//!            ["irr_front_lead", "irr_front_trail", "irr_rear_lead", "irr_rear_trail"]);
//! ```
//!
//! A missing attachment is an error at the instance:
//!
//! ```
//! let e = railcurve_codegen::compile_str(r#"
//!     component truck(car: body) { body frame { mass = 1 kg; dofs = [y]; } }
//!     model m {
//!         body car { mass = 1 kg; dofs = [y]; }
//!         use truck[front]();
//!     }"#, "m.rcm").unwrap_err();
//! assert!(e.to_string().contains("m.rcm:5:13: error: `use truck` does not bind attachment `car`"), "{e}");
//! ```
//!
//! # Flexible rails under every wheelset
//!
//! ```
//! use railcurve_codegen::{compile_str_with, NoSources, Options, RailsComponent, Sources};
//! struct One;
//! impl Sources for One {
//!     fn read(&self, _: &std::path::Path) -> Result<String, String> {
//!         Ok(r#"component flexible_rails(ws: wheelset, x_ws: m) {
//!             param k_r = 4e7 N/m;
//!             body rail_left { x = x_ws; mass = 50 kg; dofs = [y]; moving_frame_forces = 0; }
//!             body rail_right { x = x_ws; mass = 50 kg; dofs = [y]; moving_frame_forces = 0; }
//!             spring support_left between track and rail_left along y { k = k_r; }
//!             spring support_right between track and rail_right along y { k = k_r; }
//!         }"#.to_string())
//!     }
//! }
//! let src = r#"model m {
//!     for ax in [lead = 1, trail = -1] {
//!         wheelset ws[ax] { x = ax * 1.25 m; mass = 1500 kg; inertia_yaw = 700 kg*m^2; dofs = [y, yaw]; }
//!         contact wr[ax] on ws[ax] { load_left = 55 kN; load_right = 55 kN; }
//!     }
//! }"#;
//! let rails = RailsComponent { file: "rails.rcm", component: "flexible_rails" };
//! let p = compile_str_with(src, "m.rcm", &Options { sources: &One, rails: Some(rails) }).unwrap();
//! assert_eq!(p.name, "m_flexible_rails");
//! assert!(p.dofs.iter().any(|d| d.name == "rail_left[trail].y"));
//! // Without a file system the include cannot be read, and says so.
//! let e = compile_str_with(src, "m.rcm", &Options { sources: &NoSources, rails: Some(rails) });
//! assert!(e.unwrap_err().to_string().contains("cannot read the rails component file"));
//! ```
