// Drawing a pose of kinedex's 24 standard joints (72 numbers: x, y, z each, Y up) on a
// canvas, and a strip of the 31 relational features. Shared by the live and library pages.
'use strict';

const KINEDEX_BONES = [
  [0, 1], [1, 2], [2, 3], [3, 4], [0, 5], [5, 6], [6, 7], [7, 8],            // legs
  [0, 9], [9, 10], [10, 11], [11, 12], [12, 13],                              // spine, head
  [10, 14], [14, 15], [15, 16], [16, 17], [17, 18],                           // left arm
  [10, 19], [19, 20], [20, 21], [21, 22], [22, 23],                           // right arm
];
const KINEDEX_LEFT = new Set([1, 2, 3, 4, 14, 15, 16, 17, 18]);
const KINEDEX_BACKGROUND = '#0e1013';

// A view that frames a body: fitted to the poses it has seen (the body's height sets the
// scale, the root's ground position the centre), seen from the front and a little from the side.
class SkeletonView {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.height = 0;
    this.floor = null;
    this.angle = 0.5;  // radians about the vertical axis
  }
  fit(joints) {
    let lo = Infinity, hi = -Infinity;
    for (let j = 0; j < 24; ++j) { lo = Math.min(lo, joints[3 * j + 1]); hi = Math.max(hi, joints[3 * j + 1]); }
    this.height = Math.max(this.height * 0.98, hi - lo);
    this.floor = this.floor === null ? lo : Math.min(this.floor * 0.98 + lo * 0.02, lo);
  }
  draw(joints) {
    const { canvas, ctx } = this;
    ctx.fillStyle = KINEDEX_BACKGROUND;
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    if (!joints || joints.length < 72) return;
    this.fit(joints);
    const scale = 0.8 * canvas.height / (this.height || 1);
    const c = Math.cos(this.angle), s = Math.sin(this.angle);
    const rx = joints[0], rz = joints[2];
    const px = j => canvas.width / 2 + scale * ((joints[3 * j] - rx) * c + (joints[3 * j + 2] - rz) * s);
    const py = j => canvas.height * 0.92 - scale * (joints[3 * j + 1] - this.floor);
    // Ground line, then bones, then joints.
    ctx.strokeStyle = '#2a2e36';
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(0, canvas.height * 0.92);
    ctx.lineTo(canvas.width, canvas.height * 0.92);
    ctx.stroke();
    ctx.lineCap = 'round';
    ctx.lineWidth = Math.max(2, canvas.height / 80);
    for (const [a, b] of KINEDEX_BONES) {
      ctx.strokeStyle = KINEDEX_LEFT.has(b) ? '#4fc3f7' : '#e6e6e6';
      ctx.beginPath();
      ctx.moveTo(px(a), py(a));
      ctx.lineTo(px(b), py(b));
      ctx.stroke();
    }
    ctx.fillStyle = '#ffb74d';
    ctx.beginPath();
    ctx.arc(px(12), py(12), Math.max(3, canvas.height / 40), 0, 2 * Math.PI);
    ctx.fill();
  }
}

// The 31 features as rows (lower 0-10, upper 11-22, mixed 23-30), one column per pose.
class FeatureStrip {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.ctx.fillStyle = KINEDEX_BACKGROUND;
    this.ctx.fillRect(0, 0, canvas.width, canvas.height);
  }
  colour(f) { return f < 11 ? '#4fc3f7' : f < 23 ? '#81c784' : '#ffb74d'; }
  // Scrolls left by `width` pixels and draws the features (a string of 31 '0'/'1') at the right.
  push(bits, width = 2) {
    const { canvas, ctx } = this;
    ctx.drawImage(canvas, -width, 0);
    this.column(bits, canvas.width - width, width);
  }
  column(bits, x, width) {
    const { canvas, ctx } = this;
    const row = canvas.height / 31;
    ctx.fillStyle = KINEDEX_BACKGROUND;
    ctx.fillRect(x, 0, width, canvas.height);
    for (let f = 0; f < 31; ++f)
      if (bits[f] === '1') {
        ctx.fillStyle = this.colour(f);
        ctx.fillRect(x, f * row, width, Math.max(1, row - 1));
      }
  }
  // A whole clip's features, fitted to the width.
  all(features) {
    const { canvas } = this;
    const w = canvas.width / Math.max(1, features.length);
    features.forEach((bits, i) => this.column(bits, i * w, Math.ceil(w)));
  }
}

// How many pixels of a canvas differ from the background (a page's test reads it).
function kinedexInkedPixels(canvas) {
  const data = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
  let n = 0;
  for (let i = 0; i < data.length; i += 4)
    if (Math.abs(data[i] - 0x0e) + Math.abs(data[i + 1] - 0x10) + Math.abs(data[i + 2] - 0x13) > 24) ++n;
  return n;
}
