//! FMU states (`fmi2GetFMUstate` & co.): a snapshot is a clone of the model plus the
//! layer's state; its serialised form is self-describing and checksummed.
//!
//! Serialised layout (integers little endian, see [`crate::serial`]):
//!
//! | field | encoding |
//! |---|---|
//! | magic | the 8 bytes `RSFMI2ST` |
//! | format version | `u32` ([`FORMAT_VERSION`]) |
//! | modelIdentifier, GUID | length-prefixed bytes |
//! | interface, state | `u32` each |
//! | time | `f64` |
//! | terminated | `bool` |
//! | experiment | tolerance (`bool` + `f64`), start (`f64`), stop (`bool` + `f64`) |
//! | model | length-prefixed bytes of [`Model::serialize`] |
//! | checksum | `u64` FNV-1a of everything before it |

use fmi_sys::fmi2;
use model_description::hash::fnv1a64;

use super::{Fault, Instance, LayerState, Outcome};
use crate::error::ModelResult;
use crate::model::{Context, Experiment, Interface, Model};
use crate::serial::{Reader, Writer};
use crate::state_machine::State;

/// First bytes of a serialised FMU state.
pub const MAGIC: [u8; 8] = *b"RSFMI2ST";
/// Version of the serialised layout.
pub const FORMAT_VERSION: u32 = 1;

const SNAPSHOT_TAG: u64 = u64::from_le_bytes(*b"fmi2snap");

/// A stored FMU state, owned by the importer through an `fmi2FMUstate` pointer.
#[derive(Clone, Debug)]
pub(crate) struct Snapshot<M> {
    tag: u64,
    pub model: M,
    pub layer: LayerState,
}

impl<M: Model> Snapshot<M> {
    /// Hand the snapshot to the importer.
    pub fn into_handle(self: Box<Self>) -> fmi2::fmi2FMUstate {
        Box::into_raw(self).cast()
    }

    /// The snapshot behind `s`, if it is non-NULL and looks like one of ours.
    ///
    /// # Safety
    /// `s` is NULL or was returned by this FMU's `fmi2GetFMUstate` or
    /// `fmi2DeSerializeFMUstate` and not freed.
    pub unsafe fn from_handle<'a>(s: fmi2::fmi2FMUstate) -> Option<&'a mut Self> {
        // SAFETY: per the contract, a non-NULL `s` points to a live `Snapshot<M>`.
        let snapshot = unsafe { s.cast::<Self>().as_mut()? };
        (snapshot.tag == SNAPSHOT_TAG).then_some(snapshot)
    }

    /// Free the snapshot behind `s`.
    ///
    /// # Safety
    /// As [`Self::from_handle`]; `s` is not used afterwards.
    pub unsafe fn free(s: fmi2::fmi2FMUstate) -> bool {
        // SAFETY: see `from_handle`; the pointer came from `Box::into_raw`.
        match unsafe { Self::from_handle(s) } {
            Some(snapshot) => {
                snapshot.tag = 0;
                drop(unsafe { Box::from_raw(snapshot) });
                true
            }
            None => false,
        }
    }
}

impl<M: Model> Instance<M> {
    /// The current state as a snapshot.
    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            tag: SNAPSHOT_TAG,
            model: self.model.clone(),
            layer: self.layer,
        }
    }

    /// Restore a snapshot of an instance of the same interface.
    pub fn restore(&mut self, snapshot: &Snapshot<M>) -> Outcome {
        if snapshot.layer.interface != self.interface() {
            return Err(Fault::error(format!(
                "the FMU state was taken from a {:?} instance, this one is {:?}",
                snapshot.layer.interface,
                self.interface()
            )));
        }
        self.model = snapshot.model.clone();
        self.event(&format!(
            "restored state {:?} at t = {}",
            snapshot.layer.state, snapshot.layer.time
        ));
        self.layer = snapshot.layer;
        Ok(())
    }

    /// Rebuild a snapshot from [`serialize`]d bytes, for this instance's interface.
    pub fn deserialize(&self, bytes: &[u8]) -> Outcome<Snapshot<M>> {
        let fail = |what: &str| Fault::error(format!("rejected serialized FMU state: {what}"));
        let mut r = Reader::new(bytes);
        let magic = r.raw(MAGIC.len()).map_err(|e| fail(&e.message))?;
        if magic != MAGIC {
            return Err(fail("wrong magic (not an FMU state of this FMU library)"));
        }
        let version = r.u32().map_err(|e| fail(&e.message))?;
        if version != FORMAT_VERSION {
            return Err(fail(&format!(
                "format version {version}, this FMU reads version {FORMAT_VERSION}"
            )));
        }
        let info = M::info();
        let identifier = r.bytes().map_err(|e| fail(&e.message))?;
        if identifier != info.model_identifier.as_bytes() {
            let id = String::from_utf8_lossy(identifier);
            return Err(fail(&format!(
                "it belongs to model `{id}`, this is `{}`",
                info.model_identifier
            )));
        }
        let g = r.bytes().map_err(|e| fail(&e.message))?;
        let guid = &M::table().prepared().guid;
        if g != guid.as_bytes() {
            let g = String::from_utf8_lossy(g);
            return Err(fail(&format!("foreign GUID {g}, this build's is {guid}")));
        }
        let layer = read_layer(&mut r).map_err(|e| fail(&e.message))?;
        let model = r.bytes().map_err(|e| fail(&e.message))?;
        let body = bytes.len() - r.remaining();
        let checksum = r.u64().map_err(|e| fail(&e.message))?;
        r.finish().map_err(|e| fail(&e.message))?;
        if checksum != fnv1a64(&bytes[..body]) {
            return Err(fail("checksum mismatch (corrupted data)"));
        }
        if layer.interface != self.interface() || !layer.state.belongs_to(layer.interface) {
            return Err(fail(&format!(
                "state {:?} of a {:?} instance cannot be restored here",
                layer.state, layer.interface
            )));
        }
        let ctx = Context::new(layer.time, &layer.experiment, &self.logger, self.current);
        let model = M::deserialize(&ctx, model)
            .map_err(|e| fail(&format!("the model rejected its data: {}", e.message)))?;
        Ok(Snapshot {
            tag: SNAPSHOT_TAG,
            model,
            layer,
        })
    }
}

/// The serialised form of `snapshot` (see the module documentation).
pub(crate) fn serialize<M: Model>(snapshot: &Snapshot<M>) -> Vec<u8> {
    let info = M::info();
    let mut model = Vec::new();
    snapshot.model.serialize(&mut model);
    let mut out = Vec::with_capacity(model.len() + 128);
    let mut w = Writer::new(&mut out);
    w.raw(&MAGIC);
    w.u32(FORMAT_VERSION);
    w.bytes(info.model_identifier.as_bytes());
    w.bytes(M::table().prepared().guid.as_bytes());
    write_layer(&mut w, &snapshot.layer);
    w.bytes(&model);
    let checksum = fnv1a64(&out);
    Writer::new(&mut out).u64(checksum);
    out
}

fn write_layer(w: &mut Writer, l: &LayerState) {
    let interface = match l.interface {
        Interface::ModelExchange => fmi2::fmi2Type_fmi2ModelExchange,
        Interface::CoSimulation => fmi2::fmi2Type_fmi2CoSimulation,
    };
    w.u32(interface);
    w.u32(l.state as u32);
    w.f64(l.time);
    w.bool(l.terminated);
    let Experiment {
        tolerance,
        start_time,
        stop_time,
    } = l.experiment;
    let optional = |w: &mut Writer, v: Option<f64>| {
        w.bool(v.is_some());
        w.f64(v.unwrap_or(0.0));
    };
    optional(w, tolerance);
    w.f64(start_time);
    optional(w, stop_time);
}

fn read_layer(r: &mut Reader) -> ModelResult<LayerState> {
    let interface = match r.u32()? {
        fmi2::fmi2Type_fmi2ModelExchange => Interface::ModelExchange,
        fmi2::fmi2Type_fmi2CoSimulation => Interface::CoSimulation,
        other => {
            return Err(crate::ModelError::error(format!(
                "invalid interface {other}"
            )));
        }
    };
    let state = r.u32()?;
    let state = *State::ALL
        .get(state as usize)
        .ok_or_else(|| crate::ModelError::error(format!("invalid state {state}")))?;
    let time = r.f64()?;
    let terminated = r.bool()?;
    let optional = |r: &mut Reader| -> ModelResult<Option<f64>> {
        let present = r.bool()?;
        let value = r.f64()?;
        Ok(present.then_some(value))
    };
    let tolerance = optional(r)?;
    let start_time = r.f64()?;
    let stop_time = optional(r)?;
    Ok(LayerState {
        interface,
        state,
        time,
        terminated,
        experiment: Experiment {
            tolerance,
            start_time,
            stop_time,
        },
    })
}
