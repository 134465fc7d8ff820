#!/usr/bin/python3
"""Writes a KITTI raw drive folder (velodyne_points, oxts, calib_imu_to_velo.txt; the simulator's output too) as a
ROS 1 bag with Debian's python3-rosbag, an independent writer for the reader's tests and benchmarks:
  /velodyne_points  sensor_msgs/PointCloud2 (x y z intensity float32, frame "velodyne"; --time-field adds a
                    per-point `time` float32, Velodyne's convention (seconds from the message stamp): the drive's
                    velodyne_points/point_times/*.bin when it has them (the simulator's --rolling-sweep), else 0
                    for every point (compensated scans, as KITTI's))
  /gps/fix          sensor_msgs/NavSatFix (status from the OXTS position mode, covariance from its accuracy)
  /imu/data         sensor_msgs/Imu (orientation from roll/pitch/yaw, angular rate, acceleration; frame "imu_link")
  /tf_static        tf2_msgs/TFMessage: velodyne -> imu_link from calib_imu_to_velo.txt

  tools/bags/kitti_to_ros1_bag.py DRIVE_FOLDER OUT.bag [--compression none|bz2|lz4] [--frames N]
      [--fields kitti|velodyne|ouster|hesai|livox]
--fields writes the point layout of a LiDAR family (as tools/bags/kitti_to_ros2.mjs does), with per-point times
spread over a 0.1 s sweep by azimuth (the points are the drive's: these bags test the field conventions).
Run with Debian's /usr/bin/python3 (rosbag is a Debian package, not on PyPI).
"""
import argparse, calendar, glob, math, os, struct, sys, time

import rosbag
import rospy
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import Imu, NavSatFix, NavSatStatus, PointCloud2, PointField
from tf2_msgs.msg import TFMessage


def find_drive(root):
    for dirpath, dirnames, _ in os.walk(root):
        if os.path.isdir(os.path.join(dirpath, 'velodyne_points', 'data')):
            return dirpath
    sys.exit(f'{root}: no velodyne_points/data below')


def stamp(line):
    day, clock = line.strip().split(' ')
    hms, _, frac = clock.partition('.')
    secs = calendar.timegm(time.strptime(f'{day} {hms}', '%Y-%m-%d %H:%M:%S'))
    return rospy.Time(secs, int(frac.ljust(9, '0')[:9]) if frac else 0)


def read_stamps(path):
    return [stamp(l) for l in open(path) if l.strip()]


def calib_rt(path):
    vals = {}
    for line in open(path):
        key, _, rest = line.partition(':')
        vals[key.strip()] = [float(v) for v in rest.split()] if key.strip() in ('R', 'T') else None
    return vals['R'], vals['T']


def quaternion_of(R):  # row-major 3x3 -> (x, y, z, w)
    m = [R[0:3], R[3:6], R[6:9]]
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1) * 2
        return ((m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, 0.25 * s)
    i = max(range(3), key=lambda k: m[k][k]); j, k = (i + 1) % 3, (i + 2) % 3
    s = math.sqrt(1 + m[i][i] - m[j][j] - m[k][k]) * 2
    q = [0.0, 0.0, 0.0]
    q[i] = 0.25 * s; q[j] = (m[j][i] + m[i][j]) / s; q[k] = (m[k][i] + m[i][k]) / s
    return (q[0], q[1], q[2], (m[k][j] - m[j][k]) / s)


def rpy_quaternion(roll, pitch, yaw):  # R = Rz(yaw) Ry(pitch) Rx(roll)
    cr, sr, cp, sp, cy, sy = (math.cos(roll / 2), math.sin(roll / 2), math.cos(pitch / 2), math.sin(pitch / 2),
                              math.cos(yaw / 2), math.sin(yaw / 2))
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def nav_status(posmode):  # the OXTS position mode as core/io/oxts.cpp reads it; NavSatFix has no RTK states
    if posmode in (2, 3, 12, 13, 20, 21): return NavSatStatus.STATUS_FIX
    if posmode in (4, 7, 8, 14, 18, 22): return NavSatStatus.STATUS_SBAS_FIX
    if posmode in (5, 6, 9, 15, 16, 17, 23, 24): return NavSatStatus.STATUS_GBAS_FIX
    return NavSatStatus.STATUS_NO_FIX


# The LiDAR families' point layouts: (point_step, fields, writer of the extra fields at a record's offset).
F = lambda name, offset, datatype: PointField(name, offset, datatype, 1)
XYZ = [F('x', 0, PointField.FLOAT32), F('y', 4, PointField.FLOAT32), F('z', 8, PointField.FLOAT32)]
LAYOUTS = {
    'velodyne': (22, XYZ + [F('intensity', 12, 7), F('ring', 16, 4), F('time', 18, 7)], 12,
                 lambda t, ring, stamp: (16, struct.pack('<Hf', ring, t))),
    'ouster': (48, XYZ + [F('intensity', 16, 7), F('t', 20, 6), F('reflectivity', 24, 4), F('ring', 26, 4),
                          F('ambient', 28, 4), F('range', 32, 6)], 16,
               lambda t, ring, stamp: (20, struct.pack('<IHH', round(t * 1e9), 0, ring))),
    'hesai': (26, XYZ + [F('intensity', 12, 7), F('timestamp', 16, 8), F('ring', 24, 4)], 12,
              lambda t, ring, stamp: (16, struct.pack('<dH', stamp + t, ring))),
    'livox': (22, XYZ + [F('intensity', 12, 7), F('tag', 16, 2), F('line', 17, 2), F('offset_time', 18, 6)], 12,
              lambda t, ring, stamp: (16, struct.pack('<BBI', 0, ring % 6, round(t * 1e9)))),
}


def family_data(raw, family, stamp_s):
    step, _, intensity_at, extra = LAYOUTS[family]
    n = len(raw) // 16
    out = bytearray(n * step)
    for i in range(n):
        x, y, z, inten = struct.unpack_from('<ffff', raw, 16 * i)
        o = i * step
        out[o:o + 12] = raw[16 * i:16 * i + 12]
        struct.pack_into('<f', out, o + intensity_at, inten)
        t = (math.atan2(y, x) + math.pi) / (2 * math.pi) * 0.1
        ring = max(0, min(63, round((math.degrees(math.atan2(z, math.hypot(x, y))) + 25) * 64 / 28)))
        at, b = extra(t, ring, stamp_s)
        out[o + at:o + at + len(b)] = b
    return bytes(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('drive')
    ap.add_argument('out')
    ap.add_argument('--compression', default='none', choices=['none', 'bz2', 'lz4'])
    ap.add_argument('--frames', type=int, default=0)
    ap.add_argument('--time-field', action='store_true')
    ap.add_argument('--fields', default='kitti', choices=['kitti'] + sorted(LAYOUTS))
    a = ap.parse_args()
    drive = find_drive(a.drive)
    scans = sorted(glob.glob(os.path.join(drive, 'velodyne_points', 'data', '*.bin')))
    scans_all = list(scans)
    stamps = read_stamps(os.path.join(drive, 'velodyne_points', 'timestamps.txt'))
    times_dir = os.path.join(drive, 'velodyne_points', 'point_times')
    if a.frames: scans, stamps = scans[:a.frames], stamps[:a.frames]
    fields = [PointField(n, 4 * k, PointField.FLOAT32, 1) for k, n in enumerate(['x', 'y', 'z', 'intensity'])]
    step = 16
    if a.time_field:
        fields.append(PointField('time', 16, PointField.FLOAT32, 1))
        step = 20
    if a.fields != 'kitti':
        step, fields = LAYOUTS[a.fields][0], LAYOUTS[a.fields][1]
    with rosbag.Bag(a.out, 'w', compression=a.compression) as bag:
        calib = None
        for d in (drive, os.path.dirname(drive)):
            if os.path.exists(os.path.join(d, 'calib_imu_to_velo.txt')): calib = os.path.join(d, 'calib_imu_to_velo.txt'); break
        if calib:
            R, T = calib_rt(calib)
            t = TransformStamped()
            t.header.stamp = stamps[0]
            t.header.frame_id = 'velodyne'
            t.child_frame_id = 'imu_link'
            t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = T
            (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w) = quaternion_of(R)
            bag.write('/tf_static', TFMessage([t]), stamps[0])
        oxts_dir = os.path.join(drive, 'oxts', 'data')
        if os.path.isdir(oxts_dir):
            packets = sorted(glob.glob(os.path.join(oxts_dir, '*.txt')))
            oxts_stamps = read_stamps(os.path.join(drive, 'oxts', 'timestamps.txt'))
            if a.frames:  # the packets up to the last scan kept (an INS may report faster than the scans)
                keep = [i for i, st in enumerate(oxts_stamps) if st <= stamps[-1]] if len(packets) != len(scans_all) else range(a.frames)
                packets, oxts_stamps = [packets[i] for i in keep], [oxts_stamps[i] for i in keep]
            for path, st in zip(packets, oxts_stamps):
                v = [float(x) for x in open(path).read().split()]
                fix = NavSatFix()
                fix.header.stamp, fix.header.frame_id = st, 'imu_link'
                fix.status.status, fix.status.service = nav_status(int(v[27])), NavSatStatus.SERVICE_GPS
                fix.latitude, fix.longitude, fix.altitude = v[0], v[1], v[2]
                sigma = v[23] if v[23] > 0 else 10.0
                fix.position_covariance = [sigma * sigma, 0, 0, 0, sigma * sigma, 0, 0, 0, 4 * sigma * sigma]
                fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
                bag.write('/gps/fix', fix, st)
                imu = Imu()
                imu.header.stamp, imu.header.frame_id = st, 'imu_link'
                (imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w) = rpy_quaternion(v[3], v[4], v[5])
                imu.orientation_covariance = [1e-6, 0, 0, 0, 1e-6, 0, 0, 0, 1e-6]
                imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z = v[17], v[18], v[19]
                imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z = v[11], v[12], v[13]
                bag.write('/imu/data', imu, st)
        for path, st in zip(scans, stamps):
            raw = open(path, 'rb').read()
            n = len(raw) // 16
            if a.fields != 'kitti':
                data = family_data(raw, a.fields, st.to_sec())
            elif a.time_field:
                times_file = os.path.join(times_dir, os.path.basename(path))
                times = open(times_file, 'rb').read() if os.path.isdir(times_dir) else bytes(4 * n)
                if len(times) != 4 * n: sys.exit(f'{times_file}: {len(times) // 4} point times for {n} points')
                data = b''.join(raw[16 * i:16 * i + 16] + times[4 * i:4 * i + 4] for i in range(n))
            else:
                data = raw[:16 * n]
            msg = PointCloud2()
            msg.header.stamp, msg.header.frame_id = st, 'velodyne'
            msg.height, msg.width, msg.fields = 1, n, fields
            msg.is_bigendian, msg.point_step, msg.row_step, msg.is_dense = False, step, step * n, False
            msg.data = data
            bag.write('/velodyne_points', msg, st)
    print(f'{a.out}: {len(scans)} scans from {drive}')


if __name__ == '__main__':
    main()
