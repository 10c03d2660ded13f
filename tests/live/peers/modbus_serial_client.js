// Node's modbus-serial as an independent Modbus master (driven by tests/live/test_peers.py), over
// TCP or, with rtu:DEVICE, over a serial line (its serialport package, 19200 baud 8N2).
// usage: node modbus_serial_client.js PORT|rtu:DEVICE float|001   -> one JSON object on stdout
"use strict";
const ModbusRTU = require("modbus-serial");

async function attempt(fn) {
  try { return { ok: true, value: await fn() }; }
  catch (e) { return { ok: false, code: e.modbusCode === undefined ? null : e.modbusCode, message: String(e.message || e) }; }
}

function f32(words) {            // ABCD: high word first
  const b = Buffer.alloc(4); b.writeUInt16BE(words[0], 0); b.writeUInt16BE(words[1], 2); return b.readFloatBE(0);
}
function words(x) {
  const b = Buffer.alloc(4); b.writeFloatBE(x, 0); return [b.readUInt16BE(0), b.readUInt16BE(2)];
}

(async () => {
  const where = process.argv[2];
  const map = process.argv[3];
  const c = new ModbusRTU();
  if (where.startsWith("rtu:")) {
    await c.connectRTUBuffered(where.slice(4), { baudRate: 19200, parity: "none", dataBits: 8, stopBits: 2 });
  } else {
    await c.connectTCP("127.0.0.1", { port: Number(where) });
  }
  c.setID(1);
  c.setTimeout(2000);
  const out = { map };
  if (map === "float") {
    const t = await c.readHoldingRegisters(8, 2);
    out.t = f32(t.data);
    const ang = await c.readHoldingRegisters(300, 2);
    out.angle_deg = f32(ang.data);
    const w = [].concat(words(-15000.5), words(-3000.25), words(-30.0));
    out.write = await attempt(() => c.writeRegisters(200, w));
    const back = await c.readHoldingRegisters(200, 6);
    out.K = [f32(back.data.slice(0, 2)), f32(back.data.slice(2, 4)), f32(back.data.slice(4, 6))];
    out.unstable = await attempt(() => c.writeRegisters(200, words(1000.0)));
    out.fc6_clear = await attempt(() => c.writeRegister(2, 5));
    out.half = await attempt(() => c.writeRegister(201, 0));
    out.coil = await attempt(() => c.writeCoil(2, true));
    out.gap = await attempt(() => c.readHoldingRegisters(150, 1));
    out.input = await attempt(async () => (await c.readInputRegisters(300, 2)).data.length);
    out.ident = await attempt(async () => { const r = await c.readDeviceIdentification(1, 0); return r.data; });
  } else {
    const r = await c.readHoldingRegisters(300, 5);
    out.regs300 = [0, 1, 2, 3, 4].map((i) => r.buffer.readInt16BE(2 * i));
    const g = await c.readHoldingRegisters(200, 3);
    out.K_before = [0, 1, 2].map((i) => g.buffer.readInt16BE(2 * i));
    out.fc16 = await attempt(() => c.writeRegisters(200, [-15000 & 0xFFFF, -3000 & 0xFFFF, -30 & 0xFFFF]));
    out.fc6 = await attempt(() => c.writeRegister(202, -31 & 0xFFFF));
    const g2 = await c.readHoldingRegisters(200, 3);
    out.K_after = [0, 1, 2].map((i) => g2.buffer.readInt16BE(2 * i));
    out.flags = (await c.readHoldingRegisters(400, 2)).data;
  }
  c.close(() => {});
  process.stdout.write(JSON.stringify(out) + "\n");
  process.exit(0);
})().catch((e) => { process.stdout.write(JSON.stringify({ fatal: String(e) }) + "\n"); process.exit(1); });
