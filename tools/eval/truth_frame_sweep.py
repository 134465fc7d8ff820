#!/usr/bin/env python3
"""Scores trajectories against a truth whose sensor frame is turned by a fixed small rotation (yaw, pitch),
for a grid of rotations: a truth made from a GPS/IMU through an imperfect IMU-to-LiDAR calibration carries
that calibration's rotation into every relative pose, and with it a lateral error proportional to distance
that no LiDAR trajectory can remove (docs/backend-information.md, KITTI raw 0013).

  tools/eval/truth_frame_sweep.py --artslam build/tools/artslam --truth TRUTH_KITTI.txt \
      --est run/odometry_kitti.txt run/poses_kitti.txt --yaw -1.5 -1.25 0 --pitch -0.25 0
"""
import argparse, math, os, re, subprocess, tempfile


def rotation(yaw_deg, pitch_deg):
    y, p = math.radians(yaw_deg), math.radians(pitch_deg)
    rz = [[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]]
    ry = [[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]]
    return [[sum(rz[i][k] * ry[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def turned(lines, r):
    """T' = Rᵀ T R for every KITTI pose line: the same motion seen from a sensor frame turned by R."""
    rt = [[r[j][i] for j in range(3)] for i in range(3)]
    mm = lambda a, b: [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    out = []
    for line in lines:
        p = list(map(float, line.split()))
        rot = [[p[0], p[1], p[2]], [p[4], p[5], p[6]], [p[8], p[9], p[10]]]
        t = [p[3], p[7], p[11]]
        r2 = mm(mm(rt, rot), r)
        t2 = [sum(rt[i][k] * t[k] for k in range(3)) for i in range(3)]
        out.append(' '.join('%.9e' % v for v in (r2[0] + [t2[0]] + r2[1] + [t2[1]] + r2[2] + [t2[2]])))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--artslam', default='artslam')
    ap.add_argument('--truth', required=True, help='KITTI pose file (one 3x4 pose a line)')
    ap.add_argument('--est', nargs='+', required=True)
    ap.add_argument('--yaw', nargs='+', type=float, default=[0.0])
    ap.add_argument('--pitch', nargs='+', type=float, default=[0.0])
    a = ap.parse_args()
    lines = [l for l in open(a.truth) if l.strip()]
    with tempfile.TemporaryDirectory() as tmp:
        gt = os.path.join(tmp, 'truth.txt')
        print('yaw_deg pitch_deg estimate t_err_pct r_err_deg_per_100m ate_m')
        for yaw in a.yaw:
            for pitch in a.pitch:
                with open(gt, 'w') as f:
                    f.write('\n'.join(turned(lines, rotation(yaw, pitch))) + '\n')
                for est in a.est:
                    o = subprocess.run([a.artslam, 'eval', '--gt', gt, '--est', est], capture_output=True, text=True, check=True).stdout
                    k = re.search(r'KITTI\s+t_err ([\d.]+) %\s+r_err ([\d.]+)', o)
                    ate = re.search(r'ATE \[m\]\s+rmse ([\d.]+)', o)
                    print(f'{yaw:7.2f} {pitch:9.2f} {est} {k.group(1)} {k.group(2)} {ate.group(1)}')


if __name__ == '__main__':
    main()
