//! `probesim psm fk|ik`: forward and inverse kinematics of the dVRK PSM and the probe PSM.
//!
//! Everything is in the PSM base frame (origin at the remote centre of motion, shaft along −z
//! at zero yaw and pitch), in metres and radians. Output is one line of JSON.

use crate::error::CliError;
use psm::kinematics::full::straight_wrist_pose;
use psm::kinematics::{Isometry3, Point3, ProbePsm, Psm, PsmLimits, Translation3, UnitQuaternion};
use serde::Serialize;

const PSM_EXAMPLES: &str = "\
Frames: positions are in the PSM base frame: origin at the remote centre of motion (RCM), the
shaft along -z at zero outer yaw and pitch. Units: m and rad.

Examples:
  probesim psm fk --q 0 0 0.1                     full PSM, straight wrist
  probesim psm fk --q 0.2 -0.1 0.12 0.3 0.2 -0.4  full PSM, all six joints
  probesim psm fk --probe --q 0.2 -0.1 0.12       probe PSM ball centre
  probesim psm ik --xyz 0.01 -0.02 -0.12          full PSM, straight-wrist orientation
  probesim psm ik --probe --xyz 0.01 -0.02 -0.12  probe PSM";

const FK_EXAMPLES: &str = "\
Prints {\"pose\": [[4x4 homogeneous matrix, row-major]], \"xyz\": [x, y, z]}: the tool control
point (full PSM, dVRK user-guide DH table) or the probe's ball centre and tip frame (--probe,
thesis eqs. 4.2-4.4), in the PSM base frame (m). Joints outside the dVRK limits are refused.

Examples:
  probesim psm fk --q 0 0 0.1
  probesim psm fk --q 0.2 -0.1 0.12 0.3 0.2 -0.4
  probesim psm fk --probe --q 0.2 -0.1 0.12";

const IK_EXAMPLES: &str = "\
Prints {\"q\": [...]}: six joints for the full PSM, three with --probe (thesis eqs. 4.5-4.10).
--rpy gives the tool orientation as R = Rz(yaw)·Ry(pitch)·Rx(roll) in the PSM base frame.
Without --rpy the full PSM keeps a straight wrist and zero roll: the instrument lies on the
line from the RCM through the target, so q4 = q5 = q6 = 0. Unreachable targets exit with 2.

Examples:
  probesim psm ik --xyz 0.01 -0.02 -0.12
  probesim psm ik --xyz 0.01 -0.02 -0.12 --rpy 3.1 0.1 -0.2
  probesim psm ik --probe --xyz 0.01 -0.02 -0.12";

/// Arguments of `probesim psm`.
#[derive(clap::Args)]
#[command(after_help = PSM_EXAMPLES)]
pub struct PsmArgs {
    /// fk or ik.
    #[command(subcommand)]
    pub command: PsmCommand,
}

/// The kinematics queries.
#[derive(clap::Subcommand)]
pub enum PsmCommand {
    /// Forward kinematics: joint values to the tool pose.
    #[command(after_help = FK_EXAMPLES)]
    Fk(FkArgs),
    /// Inverse kinematics: a tool position (and orientation) to joint values.
    #[command(after_help = IK_EXAMPLES)]
    Ik(IkArgs),
}

/// Arguments of `probesim psm fk`.
#[derive(clap::Args)]
pub struct FkArgs {
    /// Joint values q1 q2 q3 [q4 q5 q6]: outer yaw, outer pitch (rad), insertion (m), outer roll,
    /// wrist pitch, wrist yaw (rad). Three values mean a straight wrist for the full PSM; the
    /// probe takes exactly three.
    #[arg(long, required = true, num_args = 1.., value_name = "Q", allow_negative_numbers = true)]
    pub q: Vec<f64>,
    /// Use the thesis's probe PSM (ball tip, three joints) instead of the full PSM.
    #[arg(long)]
    pub probe: bool,
}

/// Arguments of `probesim psm ik`.
#[derive(clap::Args)]
pub struct IkArgs {
    /// Target position in the PSM base frame (m): the tool control point, or the ball centre
    /// with --probe.
    #[arg(long, required = true, num_args = 3, value_names = ["X", "Y", "Z"], allow_negative_numbers = true)]
    pub xyz: Vec<f64>,
    /// Tool orientation (rad), R = Rz(yaw)·Ry(pitch)·Rx(roll); full PSM only.
    #[arg(long, num_args = 3, value_names = ["ROLL", "PITCH", "YAW"], allow_negative_numbers = true)]
    pub rpy: Option<Vec<f64>>,
    /// Use the thesis's probe PSM (ball tip, three joints) instead of the full PSM.
    #[arg(long)]
    pub probe: bool,
}

#[derive(Serialize)]
struct FkOutput {
    pose: [[f64; 4]; 4],
    xyz: [f64; 3],
}

#[derive(Serialize)]
struct IkOutput {
    q: Vec<f64>,
}

/// Runs `probesim psm`, writing JSON to `out`.
pub fn run(args: &PsmArgs, out: &mut dyn std::io::Write) -> Result<(), CliError> {
    let json = match &args.command {
        PsmCommand::Fk(fk) => to_json(&forward(fk)?)?,
        PsmCommand::Ik(ik) => to_json(&inverse(ik)?)?,
    };
    writeln!(out, "{json}")?;
    Ok(())
}

fn forward(args: &FkArgs) -> Result<FkOutput, CliError> {
    finite("--q", &args.q)?;
    let pose = if args.probe {
        let q: [f64; 3] = args
            .q
            .as_slice()
            .try_into()
            .map_err(|_| usage(format!("--q takes 3 values for the probe PSM (q1 q2 q3), got {}", args.q.len())))?;
        let probe = ProbePsm::new();
        probe.limits.check(&q).map_err(|e| usage(e.to_string()))?;
        probe.fk_pose(&q)
    } else {
        let q = match *args.q.as_slice() {
            [q1, q2, q3] => [q1, q2, q3, 0.0, 0.0, 0.0],
            [q1, q2, q3, q4, q5, q6] => [q1, q2, q3, q4, q5, q6],
            _ => {
                let n = args.q.len();
                return Err(usage(format!("--q takes 3 or 6 values for the full PSM (q1 q2 q3 [q4 q5 q6]), got {n}")));
            }
        };
        PsmLimits::dvrk_psm().check(&q).map_err(|e| usage(e.to_string()))?;
        Psm::new().fk(&q)
    };
    let m = pose.to_homogeneous();
    let t = pose.translation.vector;
    Ok(FkOutput { pose: std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)])), xyz: [t.x, t.y, t.z] })
}

fn inverse(args: &IkArgs) -> Result<IkOutput, CliError> {
    finite("--xyz", &args.xyz)?;
    let target = match *args.xyz.as_slice() {
        [x, y, z] => Point3::new(x, y, z),
        _ => {
            return Err(usage(format!("--xyz takes 3 values, got {}", args.xyz.len())));
        }
    };
    let q = if args.probe {
        if args.rpy.is_some() {
            return Err(usage(
                "--rpy does not apply with --probe: the probe's three joints set only the ball position".into(),
            ));
        }
        ProbePsm::new().ik(&target).map_err(|e| usage(e.to_string()))?.to_vec()
    } else {
        let pose = match args.rpy.as_deref() {
            Some(rpy) => {
                finite("--rpy", rpy)?;
                let [roll, pitch, yaw] = rpy else {
                    return Err(usage(format!("--rpy takes 3 values, got {}", rpy.len())));
                };
                let rotation = UnitQuaternion::from_euler_angles(*roll, *pitch, *yaw);
                Isometry3::from_parts(Translation3::from(target.coords), rotation)
            }
            None => straight_wrist_pose(&target).map_err(|e| usage(e.to_string()))?,
        };
        Psm::new().ik(&pose).map_err(|e| usage(e.to_string()))?.to_vec()
    };
    Ok(IkOutput { q })
}

fn finite(flag: &str, values: &[f64]) -> Result<(), CliError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(usage(format!("{flag} value {} is not a finite number", i + 1))),
        None => Ok(()),
    }
}

fn usage(message: String) -> CliError {
    CliError::Usage(message)
}

fn to_json<T: Serialize>(value: &T) -> Result<String, CliError> {
    serde_json::to_string(value).map_err(|e| CliError::Runtime(format!("cannot write JSON: {e}")))
}
