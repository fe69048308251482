// A .fap file as another MPEG-4 tool writes it, in Xface's layout (its sample files
// Faps/joy.fap etc. cannot be downloaded here): '#' comments, the header
// `2.1 NAME FPS N`, then per frame a mask line of 68 flags and a value line led by the frame
// number, FAP 1 (viseme) as four numbers and FAP 2 (expression) as six. The jaw opens past
// the recommended range [0, 1080] and starts below it; one lip corner and one expression
// intensity are out of range too. `expected` is what a lenient reader must report.

/** The 68-flag mask line with the flags of `ids` set. */
export function fapMask(ids) {
  return Array.from({ length: 68 }, (_, i) => (ids.includes(i + 1) ? 1 : 0)).join(' ');
}

/** {text, expected: {frames, frameRateHz, openJaw [per frame], warnings {"id field": {count, firstLine}}, ...}}. */
export function xfaceLikeFap(name = 'joy') {
  const openJaw = [-5, 0, 150, 300, 450, 600, 750, 900, 1100, 1400, 1400, 700];
  const lines = ['# written by another MPEG-4 tool', '# FAP 1 viseme, FAP 2 expression, FAP 3 open_jaw, FAP 53', `2.1 ${name} 10 ${openJaw.length}`];
  const firstLine = {};
  const note = (key) => { firstLine[key] ??= lines.length + 2; };  // the value line about to be pushed (1-based, after its mask)
  openJaw.forEach((jaw, t) => {
    const viseme = [t % 14 + 1, (t + 3) % 14 + 1, 5 * t, t % 2];
    const corner = t === 9 ? 700 : 20 * t;
    if (jaw < 0 || jaw > 1080) note('3 open_jaw');
    if (corner > 600) note('53 stretch_l_cornerlip_o');
    if (t === 4) {
      note('2 expression_intensity1');
      lines.push(fapMask([1, 2, 3, 53]), [t, ...viseme, 1, 70, 3, 20, 0, 1, jaw, corner].join(' '));
    } else {
      lines.push(fapMask([1, 3, 53]), [t, ...viseme, jaw, corner].join(' '));
    }
  });
  const count = (key) => ({
    '3 open_jaw': openJaw.filter((v) => v < 0 || v > 1080).length,
    '53 stretch_l_cornerlip_o': 1,
    '2 expression_intensity1': 1,
  })[key];
  const warnings = Object.fromEntries(Object.keys(firstLine).map((k) => [k, { count: count(k), firstLine: firstLine[k] }]));
  return {
    text: `${lines.join('\n')}\n`,
    expected: {
      name, frames: openJaw.length, frameRateHz: 10, openJaw, warnings,
      visemeOfFrame: (t) => ({ select1: t % 14 + 1, select2: (t + 3) % 14 + 1, blend: 5 * t, def: t % 2 }),
      expressionFrame: 4,
      expression: { select1: 1, intensity1: 70, select2: 3, intensity2: 20, initFace: 0, def: 1 },
    },
  };
}
