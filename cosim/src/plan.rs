//! What one run exchanges and records, resolved once to value references and
//! preallocated buffers, so that a communication step allocates nothing: per member the
//! Reals read in one `fmi2GetReal` (the outputs it sends, then the other variables that
//! are recorded or bounded), the links that set them on the receivers, the signals into
//! its inputs, and the columns of the recording.

use crate::description::{Causality, Type, Variable};
use crate::error::{EngineError, usage};
use crate::signal::Signal;
use crate::wiring::Wiring;

/// The Reals a member sends to one receiver: positions in the sender's read buffer and
/// the receiver's value references, with a buffer for the values.
pub(crate) struct Link {
    pub from: usize,
    pub to: usize,
    pub positions: Vec<usize>,
    pub vrs: Vec<u32>,
    pub values: Vec<f64>,
    /// The positions as one range, when they are consecutive (the usual case: the values
    /// are then set straight from the read buffer).
    pub run: Option<std::ops::Range<usize>>,
}

/// A wire of a type other than Real, exchanged one value at a time.
pub(crate) struct OtherWire {
    pub from: usize,
    pub output: usize,
    pub to: usize,
    pub input: usize,
}

/// A signal into some inputs of a member.
pub(crate) struct Feed {
    pub member: usize,
    pub vrs: Vec<u32>,
    pub values: Vec<f64>,
    pub signal: Signal,
}

/// Where a recorded or bounded value comes from.
#[derive(Clone, Copy)]
pub(crate) enum Source {
    /// Position in the member's read buffer.
    Read { member: usize, position: usize },
    /// Any other variable (an input, or not a Real), read on its own.
    Own { member: usize, variable: usize },
}

/// A bound on a value.
pub(crate) struct Bound {
    pub source: Source,
    pub member: usize,
    pub name: String,
    pub low: f64,
    pub high: f64,
}

/// The exchange and recording of one run.
pub(crate) struct Plan {
    /// Per member: the value references read in one call, their names, the values.
    pub read_vrs: Vec<Vec<u32>>,
    pub read_names: Vec<Vec<String>>,
    pub read_values: Vec<Vec<f64>>,
    pub links: Vec<Link>,
    pub others: Vec<OtherWire>,
    pub feeds: Vec<Feed>,
    pub record: Vec<Source>,
    pub bounds: Vec<Bound>,
}

impl Plan {
    /// Resolves the wiring, the signals, the recorded names and the bounds.
    pub fn new(
        members: &[&[Variable]],
        wiring: &Wiring,
        signals: Vec<(usize, Vec<String>, Signal)>,
        record: &[(usize, usize)],
        bounds: Vec<(usize, usize, f64, f64)>,
    ) -> Result<Self, EngineError> {
        let n = members.len();
        let mut read_vrs = vec![Vec::new(); n];
        let mut read_names: Vec<Vec<String>> = vec![Vec::new(); n];
        let mut read_index: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut add_read = |m: usize, v: usize| -> usize {
            if let Some(p) = read_index[m].iter().position(|&x| x == v) {
                return p;
            }
            let var = &members[m][v];
            read_vrs[m].push(var.vr);
            read_names[m].push(var.name.clone());
            read_index[m].push(v);
            read_index[m].len() - 1
        };
        let mut links: Vec<Link> = Vec::new();
        let mut others = Vec::new();
        for w in &wiring.wires {
            let output = &members[w.from][w.output];
            if output.kind != Type::Real {
                others.push(OtherWire {
                    from: w.from,
                    output: w.output,
                    to: w.to,
                    input: w.input,
                });
                continue;
            }
            let position = add_read(w.from, w.output);
            let vr = members[w.to][w.input].vr;
            match links.iter_mut().find(|l| l.from == w.from && l.to == w.to) {
                Some(l) => {
                    l.positions.push(position);
                    l.vrs.push(vr);
                    l.values.push(0.0);
                }
                None => links.push(Link {
                    from: w.from,
                    to: w.to,
                    positions: vec![position],
                    vrs: vec![vr],
                    values: vec![0.0],
                    run: None,
                }),
            }
        }
        for l in &mut links {
            let first = l.positions[0];
            if l.positions.iter().enumerate().all(|(i, &p)| p == first + i) {
                l.run = Some(first..first + l.positions.len());
            }
        }
        let mut source = |m: usize, v: usize| {
            let var = &members[m][v];
            if var.kind == Type::Real && var.causality != Causality::Input {
                Source::Read {
                    member: m,
                    position: add_read(m, v),
                }
            } else {
                Source::Own {
                    member: m,
                    variable: v,
                }
            }
        };
        let record = record.iter().map(|&(m, v)| source(m, v)).collect();
        let bounds = bounds
            .into_iter()
            .map(|(m, v, low, high)| Bound {
                source: source(m, v),
                member: m,
                name: members[m][v].name.clone(),
                low,
                high,
            })
            .collect();
        let feeds = signals
            .into_iter()
            .map(|(m, names, signal)| feed(members[m], m, &names, signal))
            .collect::<Result<_, _>>()?;
        let read_values = read_vrs.iter().map(|v| vec![0.0; v.len()]).collect();
        Ok(Self {
            read_vrs,
            read_names,
            read_values,
            links,
            others,
            feeds,
            record,
            bounds,
        })
    }
}

fn feed(
    variables: &[Variable],
    member: usize,
    names: &[String],
    signal: Signal,
) -> Result<Feed, EngineError> {
    signal.check(names.len())?;
    let vrs = names
        .iter()
        .map(|name| {
            let v = variables.iter().find(|v| &v.name == name).ok_or_else(|| {
                usage(format!("a signal names {name:?}, which is not a variable"))
            })?;
            if v.causality != Causality::Input || v.kind != Type::Real {
                return Err(usage(format!(
                    "a signal feeds {name:?}, which is not a Real input"
                )));
            }
            Ok(v.vr)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Feed {
        member,
        values: vec![0.0; vrs.len()],
        vrs,
        signal,
    })
}
