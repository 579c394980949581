// The DASH MPD of a BBA track (what bba_package / codec/src/dash_mpd.cpp write: one Period, one
// AdaptationSet, one Representation, a SegmentTemplate with initialization, media ($Number$ /
// $Time$ / $RepresentationID$ / $Bandwidth$) and a SegmentTimeline of <S t d r>). Text only (a
// Web Worker has no DOMParser): the attributes are read with a small tag scanner.
// parseMpd(text, baseUrl) -> { type, timescale, initialization, segments: [{number, time, duration, url}] }

function tags(text, name) {
  const out = [];
  const re = new RegExp(`<${name}\\b([^>]*)>`, 'g');
  for (let m; (m = re.exec(text));) out.push(attributes(m[1]));
  return out;
}

function attributes(s) {
  const a = {};
  const re = /([A-Za-z_:][\w:.-]*)\s*=\s*("([^"]*)"|'([^']*)')/g;
  for (let m; (m = re.exec(s));) a[m[1]] = (m[3] !== undefined ? m[3] : m[4]).replace(/&amp;/g, '&').replace(/&lt;/g, '<').replace(/&gt;/g, '>').replace(/&quot;/g, '"');
  return a;
}

function fill(template, vars) {
  return template.replace(/\$(\w*)(%0(\d+)d)?\$/g, (all, key, _f, width) => {
    if (key === '') return '$';
    if (!(key in vars)) throw new Error(`MPD: unknown template identifier $${key}$`);
    const v = String(vars[key]);
    return width ? v.padStart(Number(width), '0') : v;
  });
}

export function parseMpd(text, baseUrl) {
  const mpd = tags(text, 'MPD')[0];
  if (!mpd) throw new Error(`${baseUrl}: not a DASH MPD (no <MPD> element)`);
  const rep = tags(text, 'Representation')[0] || {};
  const st = tags(text, 'SegmentTemplate')[0];
  if (!st || !st.media || !st.initialization) throw new Error(`${baseUrl}: the MPD has no SegmentTemplate with initialization and media (the form bba_package writes)`);
  const baseTag = /<BaseURL>([^<]*)<\/BaseURL>/.exec(text);
  const base = new URL(baseTag ? baseTag[1].trim() : '.', baseUrl).href;
  const vars = { RepresentationID: rep.id || '', Bandwidth: rep.bandwidth || '' };
  const timescale = Number(st.timescale || 1);
  let number = Number(st.startNumber !== undefined ? st.startNumber : 1);
  const segments = [];
  let time = 0;
  for (const s of tags(text, 'S')) {
    if (s.t !== undefined) time = Number(s.t);
    const d = Number(s.d), r = Number(s.r || 0);
    if (!(d > 0) || r < 0) throw new Error(`${baseUrl}: SegmentTimeline <S> needs d > 0 and r >= 0 (an open-ended r=-1 is not supported)`);
    for (let k = 0; k <= r; ++k, ++number, time += d)
      segments.push({ number, time, duration: d, url: new URL(fill(st.media, { ...vars, Number: number, Time: time }), base).href });
  }
  if (segments.length === 0) throw new Error(`${baseUrl}: the MPD's SegmentTemplate has no SegmentTimeline segments`);
  return { type: mpd.type || 'static', timescale, initialization: new URL(fill(st.initialization, vars), base).href, segments };
}
