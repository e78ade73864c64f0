//! Lua 5.4 shader runtime.
//!
//! A shader file defines `function shade(led, t) return r, g, b end` (floats 0..1, clamped) and
//! optionally `function begin_frame(t) end` (called once per frame before the LEDs).
//! All indices seen from Lua are **0-based**, as in the LED map: `led.index`, `led.face`,
//! `mesh.faces[f]` (each an array `{a, b, c}` of vertex indices), `mesh.adjacency[f]`
//! (array of up to 3 neighbouring face indices), `leds[i]`. Loop with `for i = 0, mesh.count - 1`.
//!
//! Globals: `mesh` (`vertices`, `faces`, `normals`, `adjacency`, `count`, `vertex_count`,
//! `face_count`, `center`, `radius`, `min`, `max`), `leds` (the per-LED tables, also passed to
//! `shade`), helpers `hsv(h, s, v)`, `hash(a, b)` → [0,1), `noise(x, y, z)` → [0,1),
//! `geodesic(i, j)`, `geodesic_from(x, y, z)` (a table keyed by LED index, also callable as
//! `d(led)`), `wave(x)`, `triangle(x)`, `clamp(x, lo, hi)`, `mix(a, b, f)`, `smoothstep(a, b, x)`,
//! and `period` (the loop length in seconds from `--period`, `nil` without it).
//!
//! Each load runs in a fresh environment (whose `__index` is the globals), so a failed reload
//! cannot damage the last good shader. An instruction-count hook aborts any frame (or chunk load)
//! that runs more than [`Shader::instruction_limit`] VM instructions.

use super::LightError;
use super::geodesic::Geodesic;
use super::map::LedMap;
use glam::Vec3;
use mlua::{Function, HookTriggers, Lua, Table, Value, VmState};
use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::SystemTime;

/// Default VM instruction budget per frame.
pub const DEFAULT_INSTRUCTION_LIMIT: u64 = 50_000_000;
const HOOK_EVERY: u32 = 10_000;
/// Memory limit of the Lua state (bytes).
pub const MEMORY_LIMIT: usize = 512 << 20;

/// Calls `shade` for every LED from Lua (cheaper than one Rust→Lua call per LED) and stores
/// the results in a flat array `out[3i+1..3i+3]`.
const DRIVER: &str = r#"
return function(shade, leds, n, t, out)
  for i = 0, n - 1 do
    local r, g, b = shade(leds[i], t)
    local k = 3 * i
    out[k + 1] = r
    out[k + 2] = g
    out[k + 3] = b
  end
end
"#;

const PRELUDE: &str = r#"
local floor, sin, pi = math.floor, math.sin, math.pi
function wave(x) return 0.5 + 0.5 * sin(2 * pi * x) end
function triangle(x) x = x - floor(x); return x < 0.5 and 2 * x or 2 - 2 * x end
function clamp(x, lo, hi) if x < lo then return lo elseif x > hi then return hi else return x end end
function mix(a, b, f) return a + (b - a) * f end
function smoothstep(a, b, x)
  local u = (x - a) / (b - a)
  if u < 0 then u = 0 elseif u > 1 then u = 1 end
  return u * u * (3 - 2 * u)
end
function hsv(h, s, v)
  h = (h - floor(h)) * 6
  local i = floor(h)
  local f = h - i
  local p, q, r = v * (1 - s), v * (1 - s * f), v * (1 - s * (1 - f))
  if i == 0 then return v, r, p
  elseif i == 1 then return q, v, p
  elseif i == 2 then return p, v, r
  elseif i == 3 then return p, q, v
  elseif i == 4 then return r, p, v
  else return v, p, q end
end
"#;

#[derive(Clone)]
struct Loaded {
    shade: Function,
    begin: Option<Function>,
    generation: u64,
}

/// Deterministic hash of two numbers to [0, 1) (splitmix64 of their f64 bits).
pub fn hash2(a: f64, b: f64) -> f64 {
    let norm = |x: f64| if x == 0.0 { 0u64 } else { x.to_bits() };
    let z = norm(a)
        .wrapping_mul(crate::geom::GOLDEN_GAMMA)
        .wrapping_add(norm(b) ^ 0xD1B5_4A32_D192_ED03);
    (crate::geom::splitmix64_mix(z) >> 11) as f64 / (1u64 << 53) as f64
}

fn lattice(x: i64, y: i64, z: i64) -> f64 {
    hash2(
        (x.wrapping_mul(73_856_093) ^ y.wrapping_mul(19_349_663)) as f64,
        z as f64,
    )
}

/// Smooth 3D value noise in [0, 1).
pub fn noise3(x: f64, y: f64, z: f64) -> f64 {
    let (fx, fy, fz) = (x.floor(), y.floor(), z.floor());
    let (ix, iy, iz) = (fx as i64, fy as i64, fz as i64);
    let s = |t: f64| t * t * (3.0 - 2.0 * t);
    let (u, v, w) = (s(x - fx), s(y - fy), s(z - fz));
    let l = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let c = |dx, dy, dz| lattice(ix + dx, iy + dy, iz + dz);
    l(
        l(
            l(c(0, 0, 0), c(1, 0, 0), u),
            l(c(0, 1, 0), c(1, 1, 0), u),
            v,
        ),
        l(
            l(c(0, 0, 1), c(1, 0, 1), u),
            l(c(0, 1, 1), c(1, 1, 1), u),
            v,
        ),
        w,
    )
}

/// Extracts a one-line `file:line: message` from an mlua error (drops tracebacks).
pub fn describe_lua_error(e: &mlua::Error) -> String {
    let mut e = e;
    while let mlua::Error::CallbackError { cause, .. } = e {
        e = cause;
    }
    let text = match e {
        mlua::Error::SyntaxError { message, .. } => format!("syntax error: {message}"),
        mlua::Error::RuntimeError(m) => m.clone(),
        other => other.to_string(),
    };
    let text = text.split("\nstack traceback").next().unwrap_or("").trim();
    text.to_string()
}

/// The shader runtime: a Lua state with the map's tables built once, plus the loaded shader.
pub struct Shader {
    lua: Lua,
    leds: Vec<Table>,
    leds_table: Table,
    outbuf: Table,
    driver: Function,
    current: Option<Loaded>,
    good: Option<Loaded>,
    generation: u64,
    ticks: Rc<Cell<u64>>,
    limit: Rc<Cell<u64>>,
    path: Option<PathBuf>,
    stamp: Option<(SystemTime, u64)>,
    name: String,
    /// Why the last load failed, for the frames that find no shader (a live run started on a
    /// broken file keeps showing the reason, not just "no shader loaded").
    load_error: Option<String>,
}

/// What a sandboxed shader may use of `os`: clocks and dates, nothing that touches files,
/// processes or the environment.
const SAFE_OS: [&str; 3] = ["clock", "time", "date"];

/// A Lua state for shared shader files, which, like Pixelblaze patterns, come from anyone:
/// only `math`, `string`, `table`, `utf8`, `coroutine`, `os.clock`/`os.time`/`os.date` and the
/// base functions that touch nothing outside (no `dofile`, `loadfile`, `require`; `load` of
/// text only — mlua refuses binary chunks). Anything else a shader reaches for — `io.open`,
/// `os.execute`, `require` … — is a clear error naming the call.
pub fn sandboxed_lua() -> mlua::Result<Lua> {
    use mlua::{LuaOptions, StdLib};
    let libs = StdLib::MATH | StdLib::STRING | StdLib::TABLE | StdLib::UTF8 | StdLib::COROUTINE;
    let lua = Lua::new_with(libs | StdLib::OS, LuaOptions::default())?;
    let g = lua.globals();
    let refuse = |lua: &Lua, name: String| -> mlua::Result<Function> {
        lua.create_function(move |_, _: mlua::MultiValue| -> mlua::Result<()> {
            Err(mlua::Error::runtime(format!(
                "{name} is not available to shaders (sandbox; pcbend light --unsafe-lua allows it)"
            )))
        })
    };
    for name in ["dofile", "loadfile", "require"] {
        g.raw_set(name, refuse(&lua, name.to_string())?)?;
    }
    // os: the safe clocks, and a refusal for every other key
    let full_os: Table = g.get("os")?;
    let os = lua.create_table()?;
    for k in SAFE_OS {
        os.raw_set(k, full_os.get::<Value>(k)?)?;
    }
    // io and package: a table whose every field is a refusal
    for (lib, t) in [
        ("os", os),
        ("io", lua.create_table()?),
        ("package", lua.create_table()?),
    ] {
        let meta = lua.create_table()?;
        meta.raw_set(
            "__index",
            lua.create_function(move |_, (_, key): (Value, String)| {
                Err::<Value, _>(mlua::Error::runtime(format!(
                    "{lib}.{key} is not available to shaders (sandbox; pcbend light --unsafe-lua allows it)"
                )))
            })?,
        )?;
        t.set_metatable(Some(meta))?;
        g.raw_set(lib, t)?;
    }
    Ok(lua)
}

fn vec_table(lua: &Lua, v: [f64; 3]) -> mlua::Result<Table> {
    let t = lua.create_table_with_capacity(0, 3)?;
    t.raw_set("x", v[0])?;
    t.raw_set("y", v[1])?;
    t.raw_set("z", v[2])?;
    Ok(t)
}

fn build_globals(lua: &Lua, map: &LedMap, geo: Rc<Geodesic>) -> mlua::Result<Vec<Table>> {
    let g = lua.globals();
    let mesh = lua.create_table()?;
    let verts = lua.create_table()?;
    for (i, v) in map.mesh.vertices.iter().enumerate() {
        verts.raw_set(i, vec_table(lua, *v)?)?;
    }
    let faces = lua.create_table()?;
    let normals = lua.create_table()?;
    let adjacency = lua.create_table()?;
    for (i, f) in map.mesh.faces.iter().enumerate() {
        faces.raw_set(i, lua.create_sequence_from(f.iter().copied())?)?;
        let n = map.mesh.normals.get(i).copied().unwrap_or([0.0; 3]);
        normals.raw_set(i, vec_table(lua, n)?)?;
        let adj = map.adjacency.get(i).map(|a| a.as_slice()).unwrap_or(&[]);
        adjacency.raw_set(i, lua.create_sequence_from(adj.iter().copied())?)?;
    }
    let (lo, hi) = map.bounds();
    mesh.raw_set("vertices", verts)?;
    mesh.raw_set("faces", faces)?;
    mesh.raw_set("normals", normals)?;
    mesh.raw_set("adjacency", adjacency)?;
    mesh.raw_set("count", map.leds.len())?;
    mesh.raw_set("vertex_count", map.mesh.vertices.len())?;
    mesh.raw_set("face_count", map.mesh.faces.len())?;
    mesh.raw_set("min", vec_table(lua, lo.as_dvec3().to_array())?)?;
    mesh.raw_set("max", vec_table(lua, hi.as_dvec3().to_array())?)?;
    mesh.raw_set(
        "center",
        vec_table(lua, ((lo + hi) * 0.5).as_dvec3().to_array())?,
    )?;
    mesh.raw_set("radius", ((hi - lo).length() * 0.5) as f64)?;
    g.raw_set("mesh", mesh)?;

    let leds_t = lua.create_table()?;
    let mut leds = Vec::with_capacity(map.leds.len());
    let mut part = vec![0usize; map.leds.len()];
    for (k, p) in map.parts.iter().enumerate() {
        part[p.leds.clone()].fill(k);
    }
    let channel = map.channels();
    for l in &map.leds {
        let t = lua.create_table_with_capacity(0, 8)?;
        t.raw_set("index", l.index)?;
        t.raw_set("face", l.face)?;
        t.raw_set("patch", l.patch)?;
        t.raw_set("reference", l.reference.as_str())?;
        // the board (part of an assembly) it is on, and that board's controller channel
        t.raw_set("part", part[l.index])?;
        t.raw_set("channel", channel[l.index])?;
        t.raw_set("position", vec_table(lua, l.position)?)?;
        t.raw_set("normal", vec_table(lua, l.normal)?)?;
        leds_t.raw_set(l.index, &t)?;
        leds.push(t);
    }
    g.raw_set("leds", leds_t)?;

    g.raw_set(
        "hash",
        lua.create_function(|_, (a, b): (f64, Option<f64>)| Ok(hash2(a, b.unwrap_or(0.0))))?,
    )?;
    g.raw_set(
        "noise",
        lua.create_function(|_, (x, y, z): (f64, Option<f64>, Option<f64>)| {
            Ok(noise3(x, y.unwrap_or(0.0), z.unwrap_or(0.0)))
        })?,
    )?;
    let n = map.leds.len();
    let g1 = geo.clone();
    g.raw_set(
        "geodesic",
        lua.create_function(move |_, (i, j): (i64, i64)| {
            if i < 0 || j < 0 || i as usize >= n || j as usize >= n {
                return Err(mlua::Error::runtime(format!(
                    "geodesic({i}, {j}): LED index out of range 0..{}",
                    n.saturating_sub(1)
                )));
            }
            Ok(g1.between(i as usize, j as usize).unwrap_or(0.0) as f64)
        })?,
    )?;
    // Metatable for geodesic_from results: d(led) or d(i) → d[index].
    let dist_meta = lua.create_table()?;
    dist_meta.raw_set(
        "__call",
        lua.create_function(|_, (t, arg): (Table, Value)| {
            let i = match arg {
                Value::Table(l) => l.raw_get::<i64>("index")?,
                Value::Integer(i) => i,
                Value::Number(f) => f as i64,
                _ => {
                    return Err(mlua::Error::runtime(
                        "distance table: call with an LED or index",
                    ));
                }
            };
            t.raw_get::<Value>(i)
        })?,
    )?;
    let g2 = geo;
    g.raw_set(
        "geodesic_from",
        lua.create_function(move |lua, (x, y, z): (f64, f64, f64)| {
            let d = g2.from_point(Vec3::new(x as f32, y as f32, z as f32));
            let t = lua.create_table_with_capacity(d.len(), 1)?;
            for (i, v) in d.iter().enumerate() {
                t.raw_set(i, *v as f64)?;
            }
            t.set_metatable(Some(dist_meta.clone()))?;
            Ok(t)
        })?,
    )?;
    lua.load(PRELUDE).set_name("=prelude").exec()?;
    Ok(leds)
}

impl Shader {
    /// Creates the runtime for a map (builds all Lua tables once). No shader is loaded yet.
    /// A sandboxed shader runtime ([`sandboxed_lua`]).
    pub fn new(map: &LedMap) -> Result<Self, LightError> {
        Self::with_geodesic(map, Rc::new(Geodesic::new(map)))
    }

    pub fn with_geodesic(map: &LedMap, geo: Rc<Geodesic>) -> Result<Self, LightError> {
        Self::with_options(map, geo, false)
    }

    /// `unsafe_lua`: every standard library (files, processes, modules), for shaders the user
    /// trusts; otherwise the sandbox.
    pub fn with_options(
        map: &LedMap,
        geo: Rc<Geodesic>,
        unsafe_lua: bool,
    ) -> Result<Self, LightError> {
        let lua = if unsafe_lua {
            Lua::new()
        } else {
            sandboxed_lua().map_err(|e| LightError::Shader(format!("cannot set up Lua: {e}")))?
        };
        // A runaway allocation becomes a Lua "not enough memory" error instead of an abort.
        lua.set_memory_limit(MEMORY_LIMIT)
            .map_err(|e| LightError::Shader(format!("cannot set up Lua: {e}")))?;
        let ticks = Rc::new(Cell::new(0u64));
        let limit = Rc::new(Cell::new(DEFAULT_INSTRUCTION_LIMIT));
        let (tk, lm) = (ticks.clone(), limit.clone());
        let init = |e: mlua::Error| LightError::Shader(format!("cannot set up Lua: {e}"));
        lua.set_global_hook(
            HookTriggers::new().every_nth_instruction(HOOK_EVERY),
            move |_lua, debug| {
                let n = tk.get() + HOOK_EVERY as u64;
                tk.set(n);
                if n > lm.get() {
                    let src = debug.source();
                    let file = src.short_src.as_deref().unwrap_or("?").to_string();
                    let line = debug.current_line().map(|l| l.to_string()).unwrap_or("?".into());
                    return Err(mlua::Error::runtime(format!(
                        "{file}:{line}: instruction limit exceeded ({} VM instructions in one frame; infinite loop?)",
                        lm.get()
                    )));
                }
                Ok(VmState::Continue)
            },
        )
        .map_err(init)?;
        let leds = build_globals(&lua, map, geo).map_err(init)?;
        let leds_table: Table = lua.globals().raw_get("leds").map_err(init)?;
        let outbuf = lua
            .create_table_with_capacity(3 * leds.len(), 0)
            .map_err(init)?;
        for k in 1..=3 * leds.len() {
            outbuf.raw_set(k, 0.0).map_err(init)?;
        }
        let driver: Function = lua.load(DRIVER).set_name("=driver").eval().map_err(init)?;
        Ok(Self {
            lua,
            leds,
            leds_table,
            outbuf,
            driver,
            current: None,
            good: None,
            generation: 0,
            ticks,
            limit,
            path: None,
            stamp: None,
            name: String::new(),
            load_error: None,
        })
    }

    /// Number of LEDs.
    pub fn len(&self) -> usize {
        self.leds.len()
    }

    pub fn is_empty(&self) -> bool {
        self.leds.is_empty()
    }

    /// Sets the global `period` shaders see (seconds, `--period`; `nil` without one), so a
    /// shader can loop seamlessly, e.g. `sin(2 * math.pi * t / period)`. Takes effect for
    /// shaders loaded afterwards (each load copies the globals).
    pub fn set_period(&mut self, period: Option<f64>) -> Result<(), LightError> {
        self.lua
            .globals()
            .raw_set("period", period)
            .map_err(|e| LightError::Shader(format!("cannot set up Lua: {e}")))
    }

    /// Sets the per-frame VM instruction budget.
    pub fn set_instruction_limit(&mut self, n: u64) {
        self.limit.set(n.max(HOOK_EVERY as u64));
    }

    /// The instruction budget per frame.
    pub fn instruction_limit(&self) -> u64 {
        self.limit.get()
    }

    /// Compiles and runs a shader source; on success it becomes the current shader, on failure
    /// the previous one stays. `name` is used in error messages (`name:line: ...`).
    pub fn load_source(&mut self, name: &str, src: &str) -> Result<(), LightError> {
        let r = self.compile(name, src);
        self.load_error = r.as_ref().err().map(|e| match e {
            LightError::Shader(m) => m.clone(),
            other => other.to_string(),
        });
        r
    }

    fn compile(&mut self, name: &str, src: &str) -> Result<(), LightError> {
        let err = |e: mlua::Error| LightError::Shader(describe_lua_error(&e));
        // A fresh environment pre-filled with the globals (direct hits, no __index chain on
        // every helper lookup), falling back to the globals for anything added later.
        let env = self.lua.create_table().map_err(err)?;
        for pair in self.lua.globals().pairs::<Value, Value>() {
            let (k, v) = pair.map_err(err)?;
            env.raw_set(k, v).map_err(err)?;
        }
        let meta = self.lua.create_table().map_err(err)?;
        meta.raw_set("__index", self.lua.globals()).map_err(err)?;
        env.set_metatable(Some(meta)).map_err(err)?;
        self.ticks.set(0);
        self.lua
            .load(src)
            .set_name(format!("@{name}"))
            .set_environment(env.clone())
            .exec()
            .map_err(err)?;
        let shade = match env.raw_get::<Value>("shade").map_err(err)? {
            Value::Function(f) => f,
            _ => {
                return Err(LightError::Shader(format!(
                    "{name}: the shader must define `function shade(led, t) return r, g, b end`"
                )));
            }
        };
        let begin = match env.raw_get::<Value>("begin_frame").map_err(err)? {
            Value::Function(f) => Some(f),
            _ => None,
        };
        self.generation += 1;
        self.current = Some(Loaded {
            shade,
            begin,
            generation: self.generation,
        });
        self.name = name.to_string();
        Ok(())
    }

    /// Loads a shader file and remembers it for [`Shader::poll_reload`].
    pub fn load_file(&mut self, path: &Path) -> Result<(), LightError> {
        let src = std::fs::read_to_string(path).map_err(|e| LightError::Input {
            path: path.display().to_string(),
            msg: e.to_string(),
        })?;
        self.path = Some(path.to_path_buf());
        self.stamp = file_stamp(path);
        self.load_source(&path.display().to_string(), &src)
    }

    /// Reloads the shader file if its mtime or size changed. Returns `None` if unchanged,
    /// `Some(Ok)` after a successful reload, `Some(Err)` if the new version failed to load
    /// (the previous shader stays current).
    pub fn poll_reload(&mut self) -> Option<Result<(), LightError>> {
        let path = self.path.clone()?;
        let stamp = file_stamp(&path);
        if stamp == self.stamp || stamp.is_none() {
            return None;
        }
        self.stamp = stamp;
        let src = match std::fs::read_to_string(&path) {
            Ok(s) => s,
            Err(e) => {
                return Some(Err(LightError::Input {
                    path: path.display().to_string(),
                    msg: e.to_string(),
                }));
            }
        };
        Some(self.load_source(&path.display().to_string(), &src))
    }

    /// Evaluates one frame at time `t` (seconds) into `out` (one clamped RGB triple per LED).
    /// Errors (runtime error, instruction limit, bad return values) leave `out` unspecified.
    pub fn eval(&mut self, t: f64, out: &mut Vec<[f32; 3]>) -> Result<(), LightError> {
        let Some(cur) = self.current.clone() else {
            return Err(LightError::Shader(match &self.load_error {
                Some(e) => format!("no shader loaded: {e}"),
                None => "no shader loaded".into(),
            }));
        };
        let r = self.eval_with(&cur, t, out);
        if r.is_ok() {
            self.good = Some(cur);
        }
        r
    }

    /// Live-mode evaluation: like [`Shader::eval`], but if the current shader fails and an
    /// older one has worked, switches back to it and evaluates that. If nothing works the frame
    /// is black. Returns the error message, if any, to report.
    pub fn eval_live(&mut self, t: f64, out: &mut Vec<[f32; 3]>) -> Option<String> {
        match self.eval(t, out) {
            Ok(()) => None,
            Err(e) => {
                let mut msg = e.to_string();
                let cur_gen = self.current.as_ref().map(|c| c.generation);
                if let Some(good) = self.good.clone()
                    && Some(good.generation) != cur_gen
                {
                    self.current = Some(good.clone());
                    msg.push_str(" (keeping the last good shader)");
                    if self.eval_with(&good, t, out).is_ok() {
                        return Some(msg);
                    }
                }
                out.clear();
                out.resize(self.leds.len(), [0.0; 3]);
                Some(msg)
            }
        }
    }

    fn eval_with(&self, cur: &Loaded, t: f64, out: &mut Vec<[f32; 3]>) -> Result<(), LightError> {
        let err = |e: mlua::Error| {
            let msg = describe_lua_error(&e);
            if msg.contains(&self.name) {
                LightError::Shader(msg)
            } else {
                LightError::Shader(format!("{}: {msg}", self.name))
            }
        };
        out.clear();
        self.ticks.set(0);
        if let Some(b) = &cur.begin {
            b.call::<()>(t).map_err(err)?;
        }
        let n = self.leds.len();
        self.driver
            .call::<()>((&cur.shade, &self.leds_table, n, t, &self.outbuf))
            .map_err(err)?;
        for i in 0..n {
            let mut c = [0f32; 3];
            for (k, slot) in c.iter_mut().enumerate() {
                let v = match self.outbuf.raw_get::<Value>(3 * i + k + 1).map_err(err)? {
                    Value::Number(f) => f,
                    Value::Integer(n) => n as f64,
                    other => {
                        return Err(LightError::Shader(format!(
                            "{}: shade() for LED {i} must return 3 numbers r, g, b (value {} is {})",
                            self.name,
                            k + 1,
                            if other.is_nil() {
                                "missing"
                            } else {
                                other.type_name()
                            }
                        )));
                    }
                };
                *slot = if v.is_nan() {
                    0.0
                } else {
                    v.clamp(0.0, 1.0) as f32
                };
            }
            out.push(c);
        }
        Ok(())
    }
}

fn file_stamp(path: &Path) -> Option<(SystemTime, u64)> {
    let m = std::fs::metadata(path).ok()?;
    Some((m.modified().ok()?, m.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_is_deterministic_and_in_range() {
        assert_eq!(hash2(3.0, 7.0), hash2(3.0, 7.0));
        assert_eq!(hash2(0.0, 1.0), hash2(-0.0, 1.0));
        assert_ne!(hash2(3.0, 7.0), hash2(7.0, 3.0));
        let mut sum = 0.0;
        for i in 0..10_000 {
            let h = hash2(i as f64, 1.0);
            assert!((0.0..1.0).contains(&h));
            sum += h;
        }
        assert!((sum / 10_000.0 - 0.5).abs() < 0.02, "roughly uniform");
        for i in 0..1000 {
            let v = noise3(i as f64 * 0.37, 1.3, -2.1);
            assert!((0.0..1.0).contains(&v));
        }
    }

    #[test]
    fn lua_error_text_is_one_line() {
        let e = mlua::Error::RuntimeError("a.lua:3: boom\nstack traceback:\n\t[C]: in ?".into());
        assert_eq!(describe_lua_error(&e), "a.lua:3: boom");
    }
}
