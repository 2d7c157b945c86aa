// mpcde's MAVLink codec (mavlink-codec-check) against node-mavlink, an independent
// implementation: every message encoded there decodes here to the same fields, and the other way
// round; payloads with trailing zeros (truncated on the wire) included; a corrupted checksum is
// refused by both, a signed frame refused here.
//   node cross_check.mjs CODEC_CHECK
import { execFileSync } from 'node:child_process'
import { Readable } from 'node:stream'
import { common, minimal, MavLinkProtocolV2, MavLinkPacketSplitter, MavLinkPacketParser, MavLinkPacketSignature } from 'node-mavlink'

const codec = process.argv[2]
const classes = {
  HEARTBEAT: minimal.Heartbeat, SYS_STATUS: common.SysStatus, COMMAND_LONG: common.CommandLong,
  COMMAND_ACK: common.CommandAck, SET_POSITION_TARGET_LOCAL_NED: common.SetPositionTargetLocalNed,
  POSITION_TARGET_LOCAL_NED: common.PositionTargetLocalNed, LOCAL_POSITION_NED: common.LocalPositionNed,
  ATTITUDE_QUATERNION: common.AttitudeQuaternion, ODOMETRY: common.Odometry,
  EXTENDED_SYS_STATE: common.ExtendedSysState, STATUSTEXT: common.StatusText,
}
const failures = []
const fail = (what) => { failures.push(what); if (failures.length < 30) console.error('FAIL: ' + what) }

// node-mavlink's value of a field as this codec writes it in JSON.
function normalise(value, type) {
  if (typeof value === 'bigint') return Number(value)
  if (type.startsWith('char')) return String(value).replace(/\0+$/, '')
  if (Array.isArray(value)) return value.map(Number)
  return Number(value)
}
const same = (a, b) => JSON.stringify(a) === JSON.stringify(b)

// Every frame node-mavlink's splitter and parser take from BYTES, and how many it refused.
async function nodeDecode(bytes) {
  const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => {} })
  const packets = []
  await new Promise((resolve, reject) => {
    Readable.from([Buffer.from(bytes)]).pipe(splitter).pipe(new MavLinkPacketParser())
      .on('data', (p) => packets.push(p)).on('end', resolve).on('error', reject)
  })
  return { packets, invalid: splitter.invalidPackages }
}

function fieldsOf(packet, clazz) {
  const data = packet.protocol.data(packet.payload, clazz)
  const out = {}
  for (const f of clazz.FIELDS) out[f.source] = normalise(data[f.name], f.type)
  return out
}

// 1. Encoded here, decoded there.
const ours = execFileSync(codec, ['encode']).toString().trim().split('\n').map((l) => JSON.parse(l))
let truncated = 0
for (const m of ours) {
  const clazz = classes[m.name]
  const bytes = Buffer.from(m.hex, 'hex')
  if (bytes[1] < clazz.PAYLOAD_LENGTH) truncated++
  const { packets, invalid } = await nodeDecode(bytes)
  if (packets.length !== 1 || invalid !== 0) { fail(`${m.name}: node-mavlink read ${packets.length} frames, refused ${invalid}`); continue }
  const p = packets[0]
  if (p.header.msgid !== clazz.MSG_ID) fail(`${m.name}: message id ${p.header.msgid}`)
  if (p.header.sysid !== 42 || p.header.compid !== 191) fail(`${m.name}: system ${p.header.sysid}, component ${p.header.compid}`)
  const theirs = fieldsOf(p, clazz)
  for (const [k, v] of Object.entries(m.fields)) {
    if (!same(theirs[k], v)) fail(`${m.name}.${k}: encoded ${JSON.stringify(v)}, node-mavlink read ${JSON.stringify(theirs[k])}`)
  }
  if (Object.keys(theirs).length !== Object.keys(m.fields).length) fail(`${m.name}: fields ${Object.keys(theirs)} against ${Object.keys(m.fields)}`)
  // A flipped checksum byte: refused there.
  const bad = Buffer.from(bytes)
  bad[bad.length - 1] ^= 0x5a
  const refused = await nodeDecode(bad)
  if (refused.packets.length !== 0) fail(`${m.name}: node-mavlink took a frame with a bad checksum`)
}
if (truncated < Object.keys(classes).length) fail(`only ${truncated} of the frames encoded here were truncated`)

// 2. Encoded there, decoded here: random fields, the last third zero, a bad checksum, signed.
let seed = 7
const random = () => { seed = (seed * 1103515245 + 12345) % 2147483648; return seed / 2147483648 }
function randomValue(f) {
  const t = f.type
  if (t.startsWith('char')) return Array.from({ length: 1 + Math.floor(random() * (f.length - 1)) }, () => String.fromCharCode(97 + Math.floor(random() * 26))).join('')
  const one = () => {
    if (t.startsWith('float')) return Math.fround((random() - 0.5) * 2000)
    if (t.startsWith('double')) return (random() - 0.5) * 2000
    if (t.startsWith('uint64')) return BigInt(Math.floor(random() * 2 ** 40))
    if (t.startsWith('int64')) return BigInt(Math.floor((random() - 0.5) * 2 ** 40))
    const bits = f.size * 8
    const signed = t.startsWith('int')
    const v = Math.floor(random() * 2 ** bits)
    return signed ? v - 2 ** (bits - 1) : v
  }
  return f.length > 0 ? Array.from({ length: f.length }, one) : one()
}
const zeroValue = (f) => f.type.startsWith('char') ? '' : f.length > 0 ? Array(f.length).fill(f.type.includes('64') ? 0n : 0) : (f.type.includes('64') ? 0n : 0)

const protocol = new MavLinkProtocolV2(17, 33)
const lines = []
const expected = []
let seq = 0
for (const [name, clazz] of Object.entries(classes)) {
  for (const variant of ['random', 'zero tail', 'zero']) {
    const msg = new clazz()
    const n = clazz.FIELDS.length
    clazz.FIELDS.forEach((f, i) => {
      const zero = variant === 'zero' || (variant === 'zero tail' && i >= n - Math.max(1, Math.floor(n / 3)))
      msg[f.name] = zero ? zeroValue(f) : randomValue(f)
    })
    if (name === 'HEARTBEAT') msg.mavlinkVersion = variant === 'zero' ? 0 : 3
    const bytes = protocol.serialize(msg, seq++ % 256)
    const fields = {}
    for (const f of clazz.FIELDS) fields[f.source] = normalise(msg[f.name], f.type)
    lines.push(JSON.stringify({ hex: bytes.toString('hex') }))
    expected.push({ name, variant, fields, bad: false })
    const bad = Buffer.from(bytes)
    bad[bad.length - 2] ^= 0x21
    lines.push(JSON.stringify({ hex: bad.toString('hex') }))
    expected.push({ name, variant, bad: true })
  }
}
const key = MavLinkPacketSignature.key('mpcde test key')
const signedHeartbeat = new minimal.Heartbeat()
signedHeartbeat.type = 2
signedHeartbeat.mavlinkVersion = 3
const signing = new MavLinkProtocolV2(17, 33, MavLinkProtocolV2.IFLAG_SIGNED)
const signedBytes = signing.sign(signing.serialize(signedHeartbeat, 1), 1, key)
lines.push(JSON.stringify({ hex: signedBytes.toString('hex') }))
expected.push({ name: 'HEARTBEAT', signed: true })

const decoded = execFileSync(codec, ['decode'], { input: lines.join('\n') + '\n' }).toString().trim().split('\n').map((l) => JSON.parse(l))
if (decoded.length !== expected.length) fail(`the codec answered ${decoded.length} lines for ${expected.length}`)
let compared = 0
expected.forEach((e, i) => {
  const d = decoded[i]
  if (!d) return
  if (e.signed) {
    if (d.messages.length !== 0 || d.counts.signed_refused !== 1) fail(`a signed frame: ${JSON.stringify(d)}`)
    return
  }
  if (e.bad) {
    if (d.messages.length !== 0 || d.counts.bad_checksum < 1) fail(`${e.name} (${e.variant}) with a bad checksum: ${JSON.stringify(d.counts)}`)
    return
  }
  if (d.messages.length !== 1) { fail(`${e.name} (${e.variant}): the codec read ${d.messages.length} messages, counts ${JSON.stringify(d.counts)}`); return }
  const m = d.messages[0]
  if (m.name !== e.name || m.system_id !== 17 || m.component_id !== 33) fail(`${e.name}: read as ${m.name} from ${m.system_id}/${m.component_id}`)
  for (const [k, v] of Object.entries(e.fields)) {
    compared++
    if (!same(m.fields[k], v)) fail(`${e.name} (${e.variant}).${k}: node-mavlink encoded ${JSON.stringify(v)}, the codec read ${JSON.stringify(m.fields[k])}`)
  }
})
if (compared < 100) fail(`only ${compared} fields compared`)
console.log(JSON.stringify({ encoded_here: ours.length, truncated_here: truncated, encoded_there: expected.length, fields_compared: compared, failures: failures.length }))
process.exit(failures.length ? 1 : 0)
