//! `reproduce yang2016-fig8`: the co-simulation of Yang 2016 Sec. 5 (Figs. 7-8), computed by
//! [`flexhex::scenario::yang2016_fig8`]: inverse dynamics forces every 1 ms along the 2 Hz +
//! 5 Hz test trajectory, fed (linearly interpolated) to the RK4 forward dynamics at 10 kHz;
//! simulated vs desired accelerations.

use super::Args;
use crate::error::{CliResult, input_err};
use crate::progress::Bar;
use flexhex::scenario::yang2016_fig8::{Options, run as fig8};
use flexhex_io::output::{to_json, write_json};
use flexhex_io::present::mvs::{fig8_svg, print_fig8};

/// Run the target.
pub fn run(args: &Args) -> CliResult<()> {
    let o = Options::default();
    let t0 = std::time::Instant::now();
    let r = fig8(&o, &Bar::new(true)).map_err(input_err("yang2016-fig8"))?;
    let wall = t0.elapsed().as_secs_f64();
    let j = flexhex_io::present::targets::yang2016_fig8_json(&o, &r, wall);
    write_json(&args.out.join("yang2016_fig8.json"), &j)?;
    fig8_svg(&args.out.join("yang2016_fig8.svg"), &r.cosimulation)?;
    if args.json {
        println!("{}", to_json(&j)?);
    } else {
        print_fig8(
            "Fig. 8 co-simulation: max |simulated - desired| / peak over 1 s",
            &r,
        );
        println!("wrote {}", args.out.display());
    }
    Ok(())
}
