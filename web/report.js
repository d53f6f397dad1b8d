// quadnav report pages: builds the flight or batch report from window.QUADNAV_DATA with plotly.js.
// The program inlines this file, plotly.min.js and report.css into each page (no network needed).
// NED data are drawn east/north/up (x_plot = east y, y_plot = north x, z_plot = -z), so the 3D
// scene keeps a right-handed frame with altitude upwards.
(function () {
  'use strict';
  const D = window.QUADNAV_DATA;
  const root = document.getElementById('report');
  const plots = [];
  const pending = [];
  const config = { responsive: true, displaylogo: false };
  // Units of the parameters (model.md), for the axis titles of their plots.
  const PARAM_UNITS = { mass: 'kg', arm: 'm', Ixx: 'kg m²', Iyy: 'kg m²', Izz: 'kg m²',
    yaw_coeff: 'm', thrust_gain: '–', drag: 'kg/s', gravity: 'm/s²' };
  // A log axis with one tick per decade written as a power of ten.
  const LOG_AXIS = (title) => ({ type: 'log', dtick: 1, exponentformat: 'power',
    title: { text: title } });

  function el(tag, attrs, children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    for (const c of [].concat(children === undefined ? [] : children)) {
      e.appendChild(typeof c === 'string' || typeof c === 'number'
        ? document.createTextNode(String(c)) : c);
    }
    return e;
  }
  function fmt(v, digits) {
    if (v === null || v === undefined) return '–';
    if (typeof v !== 'number') return String(v);
    return Number(v.toPrecision(digits || 4)).toString();
  }
  function figures(rows) {
    return el('table', { class: 'figures' }, rows.map(([k, v, unit]) =>
      el('tr', {}, [el('th', {}, k), el('td', { class: 'num' }, fmt(v)), el('td', {}, unit || '')])));
  }
  function section(title, note) {
    root.appendChild(el('h2', {}, title));
    if (note) root.appendChild(el('p', { class: 'note' }, note));
  }
  function plot(id, cls, title, traces, layout) {
    const div = el('div', { id: id, class: 'plot ' + cls });
    root.appendChild(div);
    const base = {
      title: { text: title, font: { size: 14 } },
      margin: { l: 60, r: 20, t: 40, b: 80 },
      legend: { orientation: 'h', y: -0.3 },
      hovermode: 'closest'
    };
    pending.push(Plotly.newPlot(div, traces, Object.assign(base, layout || {}), config));
    plots.push({ id: id, title: title, traces: traces.length });
  }
  const line = (x, y, name, extra) => Object.assign({ type: 'scatter', mode: 'lines', x: x, y: y,
    name: name }, extra || {});
  const neg = (a) => a.map((v) => (v === null ? null : -v));
  const deg = (a) => a.map((v) => (v === null ? null : v * 180 / Math.PI));

  // ---------------------------------------------------------------- flight report
  function ellipse(o, z, n) {
    const xs = [], ys = [], zs = [];
    const c = Math.cos(o.yaw_rad), s = Math.sin(o.yaw_rad);
    for (let k = 0; k <= n; ++k) {
      const t = 2 * Math.PI * k / n;
      const d1 = o.semi_axes[0] * Math.cos(t), d2 = o.semi_axes[1] * Math.sin(t);
      xs.push(o.center[0] + c * d1 - s * d2);
      ys.push(o.center[1] + s * d1 + c * d2);
      zs.push(z);
    }
    return { x: xs, y: ys, z: zs };
  }
  // A closed cylinder from the floor up to its top, as one mesh (side quads and a top cap).
  function cylinderMesh(o, floorZ, name, color) {
    const n = 48, bottom = ellipse(o, floorZ, n), top = ellipse(o, o.top_z, n);
    const X = [], Y = [], Z = [], I = [], J = [], K = [];
    for (let k = 0; k < n; ++k) {
      X.push(bottom.y[k], top.y[k]); Y.push(bottom.x[k], top.x[k]); Z.push(-floorZ, -o.top_z);
    }
    X.push(o.center[1]); Y.push(o.center[0]); Z.push(-o.top_z);
    const centre = 2 * n;
    for (let k = 0; k < n; ++k) {
      const a = 2 * k, b = 2 * ((k + 1) % n);
      I.push(a, a + 1, a + 1); J.push(b, b, b + 1); K.push(a + 1, b + 1, centre);
    }
    return { type: 'mesh3d', x: X, y: Y, z: Z, i: I, j: J, k: K, name: name, color: color,
      opacity: 0.55, flatshading: true, hoverinfo: 'name', showlegend: false };
  }
  function cubeEdges(c, e) {
    const xs = [], ys = [], zs = [];
    const corner = (i) => [c[0] + ((i & 1) ? e : -e), c[1] + ((i & 2) ? e : -e),
      c[2] + ((i & 4) ? e : -e)];
    for (let i = 0; i < 8; ++i) {
      for (const bit of [1, 2, 4]) {
        if (i & bit) continue;
        const p = corner(i), q = corner(i | bit);
        xs.push(p[1], q[1], null); ys.push(p[0], q[0], null); zs.push(-p[2], -q[2], null);
      }
    }
    return { x: xs, y: ys, z: zs };
  }

  function flightScene(d) {
    const c = d.course, traces = [];
    const bx = [], by = [], bz = [];
    for (const [i, j] of c.box.edges) {
      const p = c.box.corners[i], q = c.box.corners[j];
      bx.push(p[1], q[1], null); by.push(p[0], q[0], null); bz.push(-p[2], -q[2], null);
    }
    traces.push({ type: 'scatter3d', mode: 'lines', x: bx, y: by, z: bz, name: 'box',
      line: { color: '#333', width: 3 }, hoverinfo: 'skip' });
    c.obstacles.forEach((o, i) => {
      traces.push(cylinderMesh(o, c.box.floor_z, 'obstacles[' + i + ']' +
        (o.flyable ? ' (can be flown over)' : ''), o.flyable ? '#b0b0b0' : '#6f6f6f'));
      const r = ellipse(o.inflated, o.inflated.top_z, 64);
      traces.push({ type: 'scatter3d', mode: 'lines', x: r.y, y: r.x, z: neg(r.z),
        name: 'inflated (ρ = ' + fmt(c.inflation_m, 3) + ' m)', legendgroup: 'inflated',
        showlegend: i === 0, line: { color: '#999', width: 2, dash: 'dash' }, hoverinfo: 'name' });
    });
    traces.push({ type: 'scatter3d', mode: 'lines+markers', x: d.path.y, y: d.path.x,
      z: neg(d.path.z), name: 'A* path', line: { color: '#ff7f0e', width: 3 },
      marker: { size: 2, color: '#ff7f0e' } });
    traces.push({ type: 'scatter3d', mode: 'lines', x: d.plan.y, y: d.plan.x, z: neg(d.plan.z),
      name: 'first open-loop plan', line: { color: '#9467bd', width: 3, dash: 'dot' } });
    const f = d.flight;
    traces.push({ type: 'scatter3d', mode: 'lines', x: f.y, y: f.x, z: neg(f.z), name: 'flown',
      showlegend: false, legendgroup: 'flown',
      customdata: f.t.map((t, k) => [t, f.x[k], f.y[k], f.z[k], f.speed[k]]),
      hovertemplate: 't = %{customdata[0]:.2f} s<br>p = (%{customdata[1]:.3f}, ' +
        '%{customdata[2]:.3f}, %{customdata[3]:.3f}) m (NED)<br>speed %{customdata[4]:.3f} m/s' +
        '<extra>flown</extra>',
      line: { color: f.speed, colorscale: 'Viridis', width: 6,
        colorbar: { title: { text: 'speed [m/s]' }, len: 0.6 } } });
    // The flown line is coloured by speed, which gives it no legend swatch: a legend entry of
    // its own, in the colour scale's middle.
    traces.push({ type: 'scatter3d', mode: 'lines', x: [f.y[0]], y: [f.x[0]], z: [-f.z[0]],
      name: 'flown (coloured by speed)', legendgroup: 'flown', hoverinfo: 'skip',
      line: { color: '#21918c', width: 6 } });
    const cube = cubeEdges(c.target.position, c.target.tolerance);
    traces.push({ type: 'scatter3d', mode: 'lines', x: cube.x, y: cube.y, z: cube.z,
      name: 'target tolerance ±' + fmt(c.target.tolerance) + ' m', line: { color: '#d62728' },
      hoverinfo: 'name' });
    traces.push({ type: 'scatter3d', mode: 'markers', x: [c.start[1]], y: [c.start[0]],
      z: [-c.start[2]], name: 'start', marker: { size: 6, color: '#2ca02c' } });
    const tp = c.target.position;
    traces.push({ type: 'scatter3d', mode: 'markers', x: [tp[1]], y: [tp[0]], z: [-tp[2]],
      name: 'target', marker: { size: 6, color: '#d62728', symbol: 'diamond' } });
    plot('scene', 'scene', '3D scene (east, north, up)', traces, {
      scene: { aspectmode: 'data', xaxis: { title: { text: 'east y [m]' } },
        yaxis: { title: { text: 'north x [m]' } }, zaxis: { title: { text: 'up −z [m]' } } },
      margin: { l: 0, r: 0, t: 40, b: 0 }, legend: { orientation: 'v', x: 0, y: 1 } });
  }

  function windowShapes(c) {
    const t = c.timing;
    return [
      { type: 'rect', xref: 'x', yref: 'paper', x0: t.target_time, x1: t.target_time + t.hold_time,
        y0: 0, y1: 1, fillcolor: 'rgba(44,160,44,0.12)', line: { width: 0 } },
      { type: 'line', xref: 'x', yref: 'paper', x0: t.nmpc_target_time, x1: t.nmpc_target_time,
        y0: 0, y1: 1, line: { color: '#2ca02c', width: 1, dash: 'dot' } }];
  }

  function flightPlots(d) {
    const c = d.course, f = d.flight, s = d.steps, tp = c.target.position;
    const shapes = windowShapes(c);
    const names = ['x (north)', 'y (east)', 'z (down)'], keys = ['x', 'y', 'z'];
    const colors = ['#1f77b4', '#ff7f0e', '#2ca02c'];
    const pos = [];
    keys.forEach((k, i) => {
      pos.push(line(f.t, f[k], names[i], { line: { color: colors[i] } }));
      pos.push(line([f.t[0], f.t[f.t.length - 1]], [tp[i], tp[i]], 'target ' + k,
        { line: { color: colors[i], dash: 'dash', width: 1 } }));
    });
    section('Time histories', 'Shaded: the window [T_t, T_t + T_e] in which the vehicle must ' +
      'stay within ±' + fmt(c.target.tolerance) + ' m of the target; dotted: the NMPC\'s ' +
      'tightened target time T_t − ' + c.timing.terminal_margin_steps + ' T_s.');
    plot('position', 'time', 'Position vs target [m]', pos,
      { shapes: shapes, xaxis: { title: { text: 't [s]' } } });
    plot('attitude', 'time', 'Attitude [deg]', [line(f.t, deg(f.phi), 'roll φ'),
      line(f.t, deg(f.theta), 'pitch θ'), line(f.t, deg(f.psi), 'yaw ψ')],
    { shapes: shapes, xaxis: { title: { text: 't [s]' } } });
    const L = c.limits, ends = [s.t[0], s.t[s.t.length - 1]];
    const rotors = [1, 2, 3, 4].map((i) => line(s.t, s['u' + i], 'u' + i, { line: { shape: 'hv' } }));
    rotors.push(line(ends, [L.thrust_min, L.thrust_min], 'min', { line: { color: '#000', dash: 'dash', width: 1 } }));
    rotors.push(line(ends, [L.thrust_max, L.thrust_max], 'max', { line: { color: '#000', dash: 'dash', width: 1 } }));
    rotors.push(line(ends, [L.hover_thrust, L.hover_thrust], 'hover (true vehicle)',
      { line: { color: '#888', dash: 'dot', width: 1 } }));
    plot('rotors', 'time', 'Rotor thrusts [N] (applied per control step)', rotors,
      { shapes: shapes, xaxis: { title: { text: 't [s]' } } });
    plot('total_thrust', 'time', 'Total thrust Σu [N] vs its soft limit', [
      line(f.t, f.total_thrust, 'Σu', { line: { shape: 'hv' } }),
      line([f.t[0], f.t[f.t.length - 1]], [L.total_thrust_max, L.total_thrust_max],
        'soft limit', { line: { color: '#d62728', dash: 'dash' } })],
    { shapes: shapes, xaxis: { title: { text: 't [s]' } } });
    const clear = [];
    if (f.clearance_obstacles) clear.push(line(f.t, f.clearance_obstacles, 'nearest obstacle'));
    clear.push(line(f.t, f.clearance_walls, 'nearest wall'));
    clear.push(line([f.t[0], f.t[f.t.length - 1]], [0, 0], 'contact',
      { line: { color: '#d62728', dash: 'dash' } }));
    plot('clearance', 'time', 'Clearance of the true vehicle (radius ' + fmt(L.radius) +
      ' m) to the true geometry [m]', clear, { xaxis: { title: { text: 't [s]' } } });

    // Parameters: a 3×3 grid, each estimate with its ±2σ band and the truth.
    const ptraces = [], playout = { grid: { rows: 3, columns: 3, pattern: 'independent' },
      showlegend: false, margin: { l: 50, r: 20, t: 60, b: 30 }, annotations: [] };
    s.params.forEach((p, i) => {
      const ax = i === 0 ? '' : String(i + 1);
      const xa = 'x' + ax, ya = 'y' + ax;
      if (p.sd) {
        const up = p.estimate.map((v, k) => v + 2 * p.sd[k]);
        const lo = p.estimate.map((v, k) => v - 2 * p.sd[k]);
        ptraces.push({ type: 'scatter', mode: 'lines', x: s.t.concat(s.t.slice().reverse()),
          y: up.concat(lo.reverse()), fill: 'toself', fillcolor: 'rgba(31,119,180,0.18)',
          line: { width: 0 }, name: '±2σ', hoverinfo: 'skip', xaxis: xa, yaxis: ya });
      }
      ptraces.push(line(s.t, p.estimate, 'estimate', { xaxis: xa, yaxis: ya,
        line: { color: '#1f77b4' } }));
      ptraces.push(line(ends, [p.true, p.true], 'true', { xaxis: xa, yaxis: ya,
        line: { color: '#d62728', dash: 'dash' } }));
      playout.annotations.push({ text: p.name, xref: xa + ' domain', yref: ya + ' domain',
        x: 0.5, y: 1.12, showarrow: false, font: { size: 12 } });
      playout['yaxis' + ax] = { title: { text: PARAM_UNITS[p.name] || '', standoff: 4 } };
      if (i >= 6) playout['xaxis' + ax] = { title: { text: 't [s]' } };
    });
    section('Parameter estimates', 'EKF estimate (blue) with ±2σ band, truth of the plant ' +
      '(red dashed). Some parameters enter the dynamics only in combinations; see summary.json ' +
      '"identifiable".');
    plot('params', 'tall', 'Parameter estimates vs truth', ptraces, playout);

    section('Computation');
    const fb = s.t.map((t, k) => (s.fallback[k] ? t : null)).filter((t) => t !== null);
    const fby = s.t.map((t, k) => (s.fallback[k] ? s.solve_time_s[k] : null))
      .filter((v) => v !== null);
    plot('solve_time', 'time', 'Solve time per control step [s] vs T_s', [
      line(s.t, s.solve_time_s, 'solve time', { mode: 'lines+markers', marker: { size: 3 },
        customdata: s.status, hovertemplate: 't = %{x:.2f} s: %{y:.4f} s (%{customdata})' }),
      line(ends, [c.timing.sample_time, c.timing.sample_time], 'T_s',
        { line: { color: '#d62728', dash: 'dash' } }),
      { type: 'scatter', mode: 'markers', x: fb, y: fby, name: 'fallback',
        marker: { color: '#d62728', size: 9, symbol: 'x' } }],
    { yaxis: LOG_AXIS('s'), xaxis: { title: { text: 't [s]' } } });
    // Steps whose warm start was given up and solved cold (steps.csv's cold_restart) in orange.
    const restarted = s.t.map((t, k) => Boolean(s.cold_restart && s.cold_restart[k]));
    plot('iterations', 'time',
      'Interior-point iterations per control step (orange: cold restart)', [
      { type: 'bar', x: s.t, y: s.iterations, name: 'iterations',
        marker: { color: restarted.map((r) => (r ? '#ff7f0e' : '#1f77b4')) },
        customdata: s.status.map((st, k) => st + (restarted[k] ? ', cold restart' : '')),
        hovertemplate: 't = %{x:.2f} s: %{y} iterations (%{customdata})' }],
    { xaxis: { title: { text: 't [s]' } } });
  }

  function flightHeader(d) {
    const m = d.summary, c = d.course, comp = m.compute || {};
    root.appendChild(el('h1', {}, 'quadnav flight: ' + c.name));
    if (c.description) root.appendChild(el('p', { class: 'note' }, c.description));
    root.appendChild(el('div', { class: 'verdict ' + (m.success ? 'ok' : 'fail') },
      m.success ? 'SUCCESS — reached at t = ' + fmt(m.reached_at_s) + ' s and held' : 'FAILED'));
    if (m.failures && m.failures.length) {
      root.appendChild(el('ul', { class: 'failures' }, m.failures.map((f) => el('li', {}, f))));
    }
    const rows = [
      ['min clearance', m.min_clearance_m, 'm'],
      ['max target error in window', m.max_target_error_m, 'm'],
      ['effort', m.effort, 'N²'],
      ['max total thrust (soft limit ' + fmt(m.total_thrust_limit) + ' N)', m.max_total_thrust, 'N'],
      ['compute total', comp.total_s, 's'],
      ['step median / p99 / max', [comp.step_median_s, comp.step_p99_s, comp.step_max_s]
        .map((v) => fmt(v === undefined ? null : v * 1e3, 3)).join(' / '), 'ms'],
      ['fallbacks', comp.fallbacks, '']];
    if (comp.cold_restarts !== undefined) {  // (not in summaries from before the key)
      rows.push(['cold restarts (warm start given up)', comp.cold_restarts, '']);
    }
    if (comp.presolve_status) {  // --presolve (null without one): before t = 0, in the total
      rows.push(['presolve before t = 0 (' + comp.presolve_iterations + ' iterations, ' +
        comp.presolve_status + '; in the total)', comp.presolve_s * 1e3, 'ms']);
    }
    rows.push(['perturbation', m.perturb === null ? 'course true_vehicle' : m.perturb, ''],
      ['noise / seed', m.noise + ' / ' + m.seed, '']);
    root.appendChild(figures(rows));
  }

  // ---------------------------------------------------------------- batch report
  function batchReport(d) {
    const t = d.totals;
    root.appendChild(el('h1', {}, 'quadnav verify: ' + t.runs + ' runs'));
    root.appendChild(el('div', { class: 'verdict ' + (t.feasible > 0 && t.success === t.feasible ? 'ok' : 'fail') },
      t.feasible === 0 ? 'success: no feasible run, no success rate' :
        'success ' + t.success + ' / ' + t.feasible + ' feasible = ' +
        fmt(100 * t.rate, 4) + ' % (95 % Wilson interval ' + fmt(100 * t.interval[0], 4) + ' – ' +
        fmt(100 * t.interval[1], 4) + ' %)'));
    if (d.settings && d.settings.length) {
      root.appendChild(el('p', { class: 'settings' }, d.settings.map((b) =>
        'seed ' + b.seed + ', ' + b.runs + ' runs, obstacles ' + b.obstacles + ', perturbation ' +
        b.perturb + ', noise ' + b.noise + ', solver ' + b.solver + ', delay ' + b.delay)
        .join('; ')));
    }
    root.appendChild(figures([['runs', t.runs, ''], ['feasible', t.feasible, ''],
      ['infeasible (not counted)', t.infeasible, ''], ['crashed', t.crashed, '']]));

    section('Failures by reason');
    const reasons = Object.keys(d.reasons);
    if (!reasons.length) root.appendChild(el('p', {}, 'No failures.'));
    else {
      root.appendChild(el('table', { class: 'figures' }, reasons.map((r, i) => el('tr', {}, [
        el('th', {}, el('a', { href: '#reason-' + i }, r)),
        el('td', { class: 'num' }, d.reasons[r].length)]))));
      reasons.forEach((r, i) => {
        root.appendChild(el('h3', { id: 'reason-' + i }, r));
        root.appendChild(el('ol', { class: 'replays' }, d.reasons[r].map((k) => {
          const run = d.runs[k];
          return el('li', {}, ['run ' + run.run + ': ' + (run.failures || []).join('; ') + ' — replay: ',
            el('code', {}, run.replay || '(no replay command)')]);
        })));
      });
    }

    section('Compute time');
    const ok = d.runs.filter((r) => r.total_s !== null);
    plot('hist_course', 'time', 'Compute time per course [s]', [{ type: 'histogram',
      x: ok.map((r) => r.total_s), name: 'courses', nbinsx: 30 }],
    { xaxis: { title: { text: 's' } }, yaxis: { title: { text: 'courses' } } });
    const steps = [];
    for (const r of d.runs) for (const v of (r.step_times_s || [])) steps.push(v * 1e3);
    plot('hist_step', 'time', 'Compute time per control step [ms] (all runs)', [{
      type: 'histogram', x: steps, name: 'steps', nbinsx: 60 }],
    { xaxis: { title: { text: 'ms' } }, yaxis: LOG_AXIS('steps') });

    section('Success against obstacle count and perturbation',
      'Perturbation size: the RMS relative deviation of the plant\'s 9 parameters from nominal ' +
      'in that run. Obstacle counts are spread slightly sideways so points do not overlap.');
    const feas = d.runs.filter((r) => r.feasible);
    const jitter = (r) => r.obstacles + 0.3 * (((r.run * 0.6180339887) % 1) - 0.5);
    const scatter = (ok, name, color, symbol) => {
      const rs = feas.filter((r) => !!r.success === ok);
      return { type: 'scatter', mode: 'markers', name: name, x: rs.map(jitter),
        y: rs.map((r) => 100 * r.perturbation_size), text: rs.map((r) => 'run ' + r.run),
        marker: { color: color, symbol: symbol, size: ok ? 6 : 10 } };
    };
    plot('scatter', 'time', 'Success by obstacle count and perturbation size', [
      scatter(true, 'success', '#2ca02c', 'circle'), scatter(false, 'failure', '#d62728', 'x')],
    { xaxis: { title: { text: 'obstacles' }, dtick: 1 },
      yaxis: { title: { text: 'perturbation size (RMS) [%]' } } });
    plot('rate_by_obstacles', 'time', 'Success rate by obstacle count', [{ type: 'bar',
      x: d.by_obstacles.map((b) => b.obstacles), y: d.by_obstacles.map((b) => 100 * b.rate),
      text: d.by_obstacles.map((b) => b.success + '/' + b.feasible), textposition: 'auto',
      name: 'success rate',
      error_y: { type: 'data', symmetric: false,
        array: d.by_obstacles.map((b) => 100 * (b.interval[1] - b.rate)),
        arrayminus: d.by_obstacles.map((b) => 100 * (b.rate - b.interval[0])) } }],
    { xaxis: { title: { text: 'obstacles' }, dtick: 1 },
      yaxis: { title: { text: 'success [%] (95 % Wilson interval)' }, range: [0, 105] } });
    if ((d.by_setting || []).length > 1) {
      section('Success against the batch settings',
        'One bar per batch merged into this report (verify --merge): its perturbation, faults ' +
        'with their strength, and the conditions the EKF estimated.');
      const bs = d.by_setting;
      plot('rate_by_setting', 'time', 'Success rate by fault and strength', [{ type: 'bar',
        x: bs.map((b) => b.setting), y: bs.map((b) => 100 * b.rate),
        text: bs.map((b) => b.success + '/' + b.feasible), textposition: 'auto',
        name: 'success rate',
        error_y: { type: 'data', symmetric: false,
          array: bs.map((b) => 100 * (b.interval[1] - b.rate)),
          arrayminus: bs.map((b) => 100 * (b.rate - b.interval[0])) } }],
      { xaxis: { automargin: true },
        yaxis: { title: { text: 'success [%] (95 % Wilson interval)' }, range: [0, 105] } });
    }
  }

  window.quadnavReport = { kind: D.kind, plots: plots, ready: false, error: null };
  try {
    if (D.kind === 'flight') {
      flightHeader(D);
      section('Scene', 'Drag to rotate, scroll to zoom; hover the flown path for t, position ' +
        'and speed. Light grey obstacles can be flown over; dashed outlines are the inflated ' +
        'obstacles the NMPC avoids.');
      flightScene(D);
      flightPlots(D);
    } else if (D.kind === 'batch') {
      batchReport(D);
    } else {
      throw new Error('unknown report kind ' + D.kind);
    }
  } catch (e) {
    window.quadnavReport.error = String(e);
    console.error(e);
  }
  Promise.all(pending).then(() => { window.quadnavReport.ready = true; },
    (e) => { window.quadnavReport.error = String(e); console.error(e); });
})();
