//! The hexapod in 3-D with its mode shapes: a self-contained HTML fragment (Canvas 2-D, an
//! orthographic projection, drag to orbit; no network, no library) of the base, the struts,
//! the payload and the frames {B} and {P}, with an animation of each mode
//! `x(t) = Re(phi e^{j w t})` mapped to the joint motions, from a
//! [`flexhex::model::scene::Scene`] computed by the library ([`page`], `flexhex model
//! --report`), or from the linearized modes of Yang's micro-vibration simulator
//! ([`mvs_scene`], [`mvs_page`], `flexhex mvs modes --report`).
//!
//! The page script records what it did in data attributes, so a headless browser can check
//! it: `data-frames` (frames drawn) and `data-phase` (animation phase, radians) on the
//! canvas; script errors go to `data-errors` on `<html>` ([`ERROR_HOOK`]).

use flexhex::model::scene::{ModeMotion, Scene};
use flexhex::mvs::kinematics::{LegKinematics, PlatformKinematics};
use flexhex::mvs::modes::Modes;
use flexhex::mvs::{AXIS_LABELS, Mechanism, MvsError};
use flexhex::reference::yang2016::{FEM_FIG6_HZ, FEM_FIG6_LABELS};
use flexhex::scenario::yang2016_modes::ModesComparison;
use nalgebra::Vector3;
use serde_json::json;

/// A `<script>` for the page head that records script errors and `console.error` calls
/// into the `data-errors` attribute of `<html>` (checked by the browser test).
pub const ERROR_HOOK: &str = "<script>(function(){var d=document.documentElement;function rec(m){d.setAttribute('data-errors',(d.getAttribute('data-errors')||'')+m+';');}window.addEventListener('error',function(e){rec('error: '+(e.message||(e.target&&e.target.src)||'resource'));},true);var ce=console.error;console.error=function(){rec('console: '+Array.prototype.join.call(arguments,' '));ce.apply(console,arguments);};})();</script>";

/// The scene as the JSON the page script reads (m, Hz).
pub fn scene_json(s: &Scene) -> serde_json::Value {
    json!({
        "name": s.name,
        "base": s.base_b,
        "payload": s.payload_b,
        "com": s.com_b,
        "r_bp": s.r_bp,
        "modes": s.modes.iter().map(|m| json!({
            "f_hz": m.frequency_hz,
            "chi": m.chi,
            "d": m.joint_motion_b,
            "dl": m.strut_dl,
        })).collect::<Vec<_>>(),
    })
}

const SCRIPT: &str = r#"
(function(){
var S = SCENE, cv = document.getElementById(ID), ctx = cv.getContext('2d');
var sel = document.getElementById(ID + '-mode'), amp = document.getElementById(ID + '-amp');
var info = document.getElementById(ID + '-info');
var yaw = 0.6, pitch = 0.35, mode = S.modes.length ? 0 : -1, t0 = null, frames = 0;
var all = S.base.concat(S.payload), c = [0,0,0], size = 0;
all.forEach(function(p){ for (var k = 0; k < 3; k++) c[k] += p[k] / all.length; });
all.forEach(function(p){ size = Math.max(size, Math.hypot(p[0]-c[0], p[1]-c[1], p[2]-c[2])); });
function proj(p){
  var x = p[0]-c[0], y = p[1]-c[1], z = p[2]-c[2];
  var x1 = Math.cos(yaw)*x - Math.sin(yaw)*y, y1 = Math.sin(yaw)*x + Math.cos(yaw)*y;
  var z2 = Math.cos(pitch)*z - Math.sin(pitch)*y1;
  var s = 0.42 * Math.min(cv.width, cv.height) / size;
  return [cv.width/2 + s*x1, cv.height/2 - s*z2];
}
function hull(ps){ // joint centres in angular order about their centroid (a closed outline)
  var m = [0,0]; ps.forEach(function(p){ m[0] += p[0]/ps.length; m[1] += p[1]/ps.length; });
  return ps.map(function(p, i){ return [Math.atan2(p[1]-m[1], p[0]-m[0]), i]; })
    .sort(function(a, b){ return a[0]-b[0]; }).map(function(a){ return a[1]; });
}
var ob = hull(S.base), op = hull(S.payload);
function poly(ps, order, fill, stroke){
  ctx.beginPath(); order.forEach(function(i, k){ var q = proj(ps[i]); if (k) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]); });
  ctx.closePath(); ctx.fillStyle = fill; ctx.fill(); ctx.strokeStyle = stroke; ctx.lineWidth = 1.5; ctx.stroke();
}
function axes(o, r, len, name){
  var col = ['#d62728', '#2ca02c', '#1f77b4'];
  for (var a = 0; a < 3; a++) {
    var e = [o[0]+len*r[a][0], o[1]+len*r[a][1], o[2]+len*r[a][2]], p = proj(o), q = proj(e);
    ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.strokeStyle = col[a]; ctx.lineWidth = 2; ctx.stroke();
    ctx.fillStyle = col[a]; ctx.fillText(name + '.' + 'xyz'[a], q[0]+3, q[1]-3);
  }
}
function cross(a, b){ return [a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0]]; }
function draw(now){
  if (t0 === null) t0 = now;
  var ph = 2*Math.PI*((now - t0)/1500 % 1), a = mode >= 0 ? Math.cos(ph) * parseFloat(amp.value) * size : 0;
  var m = mode >= 0 ? S.modes[mode] : null;
  var pay = S.payload.map(function(p, i){ return m ? [p[0]+a*m.d[i][0], p[1]+a*m.d[i][1], p[2]+a*m.d[i][2]] : p; });
  var th = m ? [a*m.chi[0], a*m.chi[1], a*m.chi[2]] : [0,0,0], tr = m ? [a*m.chi[3], a*m.chi[4], a*m.chi[5]] : [0,0,0];
  var com = [S.com[0]+tr[0], S.com[1]+tr[1], S.com[2]+tr[2]];
  var rp = S.r_bp.map(function(e){ var w = cross(th, e); return [e[0]+w[0], e[1]+w[1], e[2]+w[2]]; });
  ctx.setTransform(1,0,0,1,0,0); ctx.fillStyle = '#ffffff'; ctx.fillRect(0, 0, cv.width, cv.height);
  ctx.font = '12px sans-serif';
  poly(S.base, ob, 'rgba(120,120,120,0.25)', '#555');
  var sc = ['#1f77b4','#d62728','#2ca02c','#ff7f0e','#9467bd','#8c564b'];
  for (var i = 0; i < 6; i++) {
    var p = proj(S.base[i]), q = proj(pay[i]);
    ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.strokeStyle = sc[i]; ctx.lineWidth = 3; ctx.stroke();
    ctx.fillStyle = '#000'; ctx.fillText(String(i+1), (p[0]+q[0])/2+4, (p[1]+q[1])/2);
    [p, q].forEach(function(r){ ctx.beginPath(); ctx.arc(r[0], r[1], 3, 0, 2*Math.PI); ctx.fillStyle = '#222'; ctx.fill(); });
  }
  poly(pay, op, 'rgba(31,119,180,0.25)', '#1f4e79');
  axes([0,0,0], [[1,0,0],[0,1,0],[0,0,1]], 0.35*size, 'B');
  axes(com, rp, 0.3*size, 'P');
  ctx.fillStyle = '#000';
  ctx.fillText(m ? ('mode ' + (mode+1) + ': ' + m.f_hz.toPrecision(4) + ' Hz (shown at 1 cycle per 1.5 s)') : 'home pose', 8, 16);
  frames++; cv.setAttribute('data-frames', String(frames)); cv.setAttribute('data-phase', ph.toFixed(4));
  requestAnimationFrame(draw);
}
S.modes.forEach(function(m, k){
  var o = document.createElement('option'); o.value = String(k);
  o.textContent = 'mode ' + (k+1) + ': ' + m.f_hz.toPrecision(4) + ' Hz'; sel.appendChild(o);
});
var o = document.createElement('option'); o.value = '-1'; o.textContent = 'home (no motion)'; sel.appendChild(o);
function show(){
  mode = parseInt(sel.value, 10);
  var m = mode >= 0 ? S.modes[mode] : null;
  info.textContent = m ? ('strut length changes (scaled shape, largest joint motion 1): ' + m.dl.map(function(x, i){ return 'dl' + (i+1) + ' = ' + x.toFixed(3); }).join(', ')) : '';
}
sel.addEventListener('change', show); show();
var drag = null;
cv.addEventListener('pointerdown', function(e){ drag = [e.clientX, e.clientY, yaw, pitch]; cv.setPointerCapture(e.pointerId); });
cv.addEventListener('pointermove', function(e){ if (!drag) return; yaw = drag[2] + (e.clientX - drag[0])*0.01; pitch = Math.max(-1.5, Math.min(1.5, drag[3] + (e.clientY - drag[1])*0.01)); });
cv.addEventListener('pointerup', function(){ drag = null; });
draw(performance.now());
})();
"#;

/// The 3-D view as an HTML fragment (canvas, mode selector, amplitude slider and script),
/// `id` unique in its page. Include [`ERROR_HOOK`] in the page head.
pub fn fragment(id: &str, s: &Scene) -> String {
    fragment_with(id, s, "the payload centre of mass")
}

/// [`fragment`] with the origin of the drawn frame {P} described as `p_origin`.
fn fragment_with(id: &str, s: &Scene, p_origin: &str) -> String {
    let data = scene_json(s).to_string().replace("</", "<\\/");
    let script = SCRIPT
        .replace("ID", &format!("'{id}'"))
        .replace("SCENE", &data);
    format!(
        "<div class=\"fx3d\"><canvas id=\"{id}\" class=\"fx3d-canvas\" width=\"720\" height=\"520\" data-frames=\"0\" style=\"border:1px solid #ccc;touch-action:none;cursor:grab\"></canvas>\n\
         <div><label>mode <select id=\"{id}-mode\"></select></label> <label>amplitude <input id=\"{id}-amp\" type=\"range\" min=\"0\" max=\"0.3\" step=\"0.01\" value=\"0.12\"></label> <span style=\"color:#555\">drag to orbit; base grey, payload blue, struts numbered 1-6, frames {{B}} at the base origin and {{P}} at {p_origin} (x red, y green, z blue)</span></div>\n\
         <p id=\"{id}-info\" style=\"color:#555;font-size:90%\"></p></div>\n<script>{script}</script>\n"
    )
}

/// A whole page: the 3-D view of `s` and a table of its modes.
pub fn page(title: &str, s: &Scene) -> String {
    let mut rows = String::new();
    for (k, m) in s.modes.iter().enumerate() {
        rows.push_str(&format!(
            "<tr><td>{}</td><td>{:.4}</td><td>{}</td></tr>",
            k + 1,
            m.frequency_hz,
            m.chi
                .iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>{ERROR_HOOK}\n<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:3px 8px}}</style></head><body>\n<h1>{t}</h1>\n<p>The hexapod <b>{n}</b> at home, and its natural modes <code>K v = w^2 Mp v</code> (Chen 2001 eq. 1.9 undamped) as payload motions <code>chi = J^-1 v</code> animated as <code>x(t) = Re(phi e^(j w t))</code>.</p>\n{frag}\n<h2>Modes</h2><table><tr><th>mode</th><th>frequency (Hz)</th><th>chi = [theta (rad); T (m)], scaled: largest joint motion 1 m</th></tr>{rows}</table>\n</body></html>\n",
        t = xml(title),
        n = xml(&s.name),
        frag = fragment("view3d", s)
    )
}

/// The scene of Yang's micro-vibration simulator at home with its linearized modes
/// `K0 phi = w^2 M0 phi` ([`flexhex::mvs::modes::linear_modes`]; `phi` in Yang's order
/// `[x, y, z, gamma, beta, alpha]`). Each shape is mapped to the drawn motion by the
/// simulator's own kinematics at home (Yang 2016 eqs. 1-3 and 8-26): the payload joint `p_i`
/// moves by `dp_i = J_p(p_i) phi` (`J_p = [E_3, -[r]x E]`, eq. 3), the frame {P} (origin at the
/// centre of the upper joints, `[0, 0, H]`) by `chi = [E phi_rot; phi_trans]`
/// (`[angular; linear]`, flexhex's order), the actuator `i` by `dd_i = j_d,i phi`. As in
/// [`flexhex::model::scene::scene`], each shape is scaled so that its largest joint motion is
/// 1 m; in time it is `x(t) = Re(phi e^{j w t}) = phi cos(w t)` (real undamped shape).
///
/// # Errors
/// [`MvsError`] from the leg kinematics at home (an unreachable or singular leg).
pub fn mvs_scene(name: &str, mech: &Mechanism, modes: &Modes) -> Result<Scene, MvsError> {
    let zero = flexhex::Vector6::zeros();
    let plat = PlatformKinematics::new(mech, &zero, &zero);
    let arr = |v: &Vector3<f64>| [v.x, v.y, v.z];
    let rel: [Vector3<f64>; 6] = std::array::from_fn(|i| plat.r_bp * mech.platform_p[i]);
    let mut out = Vec::with_capacity(6);
    for k in 0..6 {
        let phi = modes.mode_shapes.column(k).into_owned();
        let d: [Vector3<f64>; 6] = std::array::from_fn(|i| plat.point_jacobian(&rel[i]) * phi);
        let largest = d.iter().map(|x| x.norm()).fold(0.0, f64::max);
        let sc = if largest > 0.0 { 1.0 / largest } else { 0.0 };
        let phi = phi * sc;
        let theta = plat.angular_jacobian() * phi;
        let mut dl = [0.0; 6];
        for (i, x) in dl.iter_mut().enumerate() {
            *x = LegKinematics::new(mech, i, &plat, &phi)?.d_dot;
        }
        out.push(ModeMotion {
            frequency_hz: modes.natural_frequencies_hz[k],
            chi: [theta.x, theta.y, theta.z, phi[0], phi[1], phi[2]],
            joint_motion_b: std::array::from_fn(|i| arr(&(d[i] * sc))),
            strut_dl: dl,
        });
    }
    let m = plat.r_bp;
    Ok(Scene {
        name: name.to_string(),
        base_b: std::array::from_fn(|i| arr(&mech.base_b[i])),
        payload_b: std::array::from_fn(|i| arr(&(plat.t + rel[i]))),
        com_b: arr(&plat.t),
        r_bp: std::array::from_fn(|j| arr(&m.column(j).into_owned())),
        modes: out,
    })
}

/// The page of `flexhex mvs modes --report`: the 3-D view of the simulator `s` (from
/// [`mvs_scene`]) with each mode animated, and the table of the modes of `c` beside the
/// FEM body modes of Yang 2016 Fig. 6.
pub fn mvs_page(c: &ModesComparison, s: &Scene) -> String {
    let mut rows = String::new();
    for (k, m) in s.modes.iter().enumerate() {
        rows.push_str(&format!(
            "<tr><td>{}</td><td>{:.4}</td><td>{}</td><td>{:.2} ({})</td><td>{:+.1}</td><td>{}</td></tr>",
            k + 1,
            m.frequency_hz,
            AXIS_LABELS[c.modes.dominant_axis[k].min(5)],
            FEM_FIG6_HZ[k],
            xml(FEM_FIG6_LABELS[k]),
            c.deviation_percent[k],
            m.strut_dl
                .iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>{ERROR_HOOK}\n<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:3px 8px}}</style></head><body>\n<h1>{t}</h1>\n<p>Yang's 6-DOF micro-vibration simulator (Yang 2016, Table 1; height H = {h:.4} m, actuator rest length d0 = {d0:.4} m) at home, and its linearized modes <code>K0 phi = w^2 M0 phi</code> (the tangent stiffness of the Kane model, eq. 61, about home) animated as <code>x(t) = Re(phi e^(j w t))</code>, mapped to the joints by the simulator's kinematics (eqs. 1-3, 8-26). Coordinates in the table are Yang's <code>[x, y, z, gamma, beta, alpha]</code>.</p>\n{frag}\n<h2>Modes</h2><table><tr><th>mode</th><th>frequency (Hz)</th><th>dominant coordinate</th><th>FEM, Fig. 6 (Hz)</th><th>deviation (%)</th><th>actuator length changes dd1..dd6 (m, largest joint motion 1 m)</th></tr>{rows}</table>\n</body></html>\n",
        t = "flexhex mvs modes: the micro-vibration simulator in 3-D",
        h = c.height,
        d0 = c.actuator_rest_length,
        frag = fragment_with("view3d", s, "the centre of the upper joints")
    )
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn page_is_self_contained_and_carries_the_modes() {
        let s = flexhex::model::scene::scene(&flexhex::reference::uw()).unwrap();
        let p = page("uw", &s);
        assert!(!p.contains("http://") && !p.contains("https://") && !p.contains(" src="));
        assert!(p.contains("data-frames") && p.contains("\"f_hz\""));
        assert_eq!(p.matches("<canvas").count(), 1);
    }

    #[test]
    fn mvs_scene_maps_each_mode_to_joint_motions_of_unit_largest_norm() {
        let params = flexhex::reference::yang2016::params();
        let mech = Mechanism::new(&params).unwrap();
        let c = flexhex::scenario::yang2016_modes::compare(&params).unwrap();
        let s = mvs_scene("yang2016", &mech, &c.modes).unwrap();
        assert_eq!(s.modes.len(), 6);
        for (k, m) in s.modes.iter().enumerate() {
            assert_eq!(m.frequency_hz, c.modes.natural_frequencies_hz[k]);
            let largest = m
                .joint_motion_b
                .iter()
                .map(|d| Vector3::from(*d).norm())
                .fold(0.0, f64::max);
            assert!((largest - 1.0).abs() < 1e-12, "mode {}: {largest}", k + 1);
            // a rigid motion: dp_i = theta x (p_i - o) + T for every joint
            let th = Vector3::new(m.chi[0], m.chi[1], m.chi[2]);
            let t = Vector3::new(m.chi[3], m.chi[4], m.chi[5]);
            for i in 0..6 {
                let r = Vector3::from(s.payload_b[i]) - Vector3::from(s.com_b);
                let want = th.cross(&r) + t;
                assert!((Vector3::from(m.joint_motion_b[i]) - want).norm() < 1e-9);
            }
        }
        let p = mvs_page(&c, &s);
        assert!(!p.contains("http://") && !p.contains("https://") && !p.contains(" src="));
        assert!(p.contains("centre of the upper joints") && p.contains("data-frames"));
    }
}
