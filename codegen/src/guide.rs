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
