"""teach: waypoints from a teach pendant, validated, become the taught path.

Two ways in: a whole ``teach_pendant/waypoints`` PoseArray (first pose the start, last the
goal, the others via points), or one ``teach_pendant/point`` at a time, then the
``teach_pendant/commit`` service (``teach_pendant/clear`` empties the pending list).

Checks (nodes.common waypoints_from_pose_array on the message itself, then core
validate_waypoints and the arm model from ``robot_description``): frame, at least a start and
a goal, finite positions and orientations, no point repeating the previous one, every point
reachable with the tool pointing down within the joint limits, and (``check_path``) the
spline through them too.
Accepted waypoints are published on ``taught_path`` (latched); rejected ones are reported with
the reason on ``teach/rejections`` and change nothing (the previous taught path stays).
"""

from __future__ import annotations

from typing import Any

from geometry_msgs.msg import PointStamped, PoseArray
import numpy as np
from rclpy.node import Node
from std_msgs.msg import String
from std_srvs.srv import Trigger

from contact_path_teach.core.errors import UnreachableError, WaypointError
from contact_path_teach.core.path import validate_waypoints
from contact_path_teach.core.trajectory import path_trajectory
from contact_path_teach.nodes.common import (
    FRAME_ID,
    Allowed,
    MessageError,
    arm_from_description_message,
    declare,
    latched_qos,
    points_to_pose_array,
    reliable_qos,
    run_node,
    serve_endpoints,
    tool_quaternion,
    waypoints_from_pose_array,
)

__all__ = ['TeachNode', 'main']


class TeachNode(Node):
    """teach_pendant/* -> taught_path or teach/rejections; see the module docstring."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('teach', **kwargs)
        self.min_separation = declare(self, 'min_separation', 1e-3,
                                      'consecutive waypoints closer than this repeat a point '
                                      '[m]', allowed=Allowed(low=0.0, high=0.1))
        self.check_path = declare(self, 'check_path', True,
                                  'also check that the spline through the waypoints is '
                                  'reachable with the tool down [bool]')
        self.frame_id = declare(self, 'frame_id', FRAME_ID,
                                'frame waypoints must be given in (empty frame_id accepted) [-]')
        self.arm_name = declare(self, 'arm', '',
                                'arm file (config/arms/<arm>.yaml, or a path) with what '
                                'robot_description does not say; empty = the one named after '
                                "robot_description's robot [-]")
        self.arm = None
        self._queued: tuple[np.ndarray, str] | None = None   # waiting for robot_description
        self._pending: list[np.ndarray] = []
        self.accepted = 0
        self.rejected = 0

        self.taught_pub = self.create_publisher(PoseArray, 'taught_path', latched_qos())
        self.reject_pub = self.create_publisher(String, 'teach/rejections', reliable_qos(10))
        self.pending_pub = self.create_publisher(PoseArray, 'teach_pendant/pending',
                                                 latched_qos())
        self.create_subscription(String, 'robot_description', self._on_description,
                                 latched_qos())
        self.create_subscription(PoseArray, 'teach_pendant/waypoints', self._on_waypoints,
                                 reliable_qos(10))
        self.create_subscription(PointStamped, 'teach_pendant/point', self._on_point,
                                 reliable_qos(100))
        self.create_service(Trigger, 'teach_pendant/commit', self._on_commit)
        self.create_service(Trigger, 'teach_pendant/clear', self._on_clear)
        serve_endpoints(self)
        self.get_logger().info('waiting for teach_pendant/waypoints or teach_pendant/point')

    # --- checks --------------------------------------------------------------------------
    def check(self, points: np.ndarray) -> np.ndarray:
        """The waypoints if usable, else WaypointError with the reason."""
        pts = validate_waypoints(points, self.min_separation)
        arm = self.arm
        q, excess = arm.ik_tool_down(pts)
        for i in range(len(pts)):
            where = f'waypoint {i} {np.round(pts[i], 3).tolist()}'
            if excess[i] > 0:
                raise UnreachableError(f'{where} is {excess[i] * 1000:.0f} mm out of reach '
                                       'with the tool pointing down')
            if not arm.within_limits(q[i]):
                bad = [arm.joint_names[j] for j in range(6)
                       if not arm.lower[j] <= q[i, j] <= arm.upper[j]]
                raise UnreachableError(f'{where} needs {bad} beyond their limits with the '
                                       'tool pointing down')
        if self.check_path:
            try:
                path_trajectory(arm, pts, 0.05, 0.01, q[0])
            except UnreachableError as exc:
                raise UnreachableError(f'the path through the waypoints: {exc}') from None
        return pts

    def _teach(self, points: np.ndarray, frame_id: str, source: str) -> tuple[bool, str]:
        if frame_id and frame_id != self.frame_id:
            return self._reject(f'{source}: frame {frame_id!r} not supported, give the '
                                f'points in {self.frame_id!r}')
        try:
            pts = self.check(points)
        except WaypointError as exc:
            return self._reject(f'{source}: {exc}')
        stamp = self.get_clock().now().to_msg()
        self.taught_pub.publish(points_to_pose_array(pts, self.frame_id, stamp,
                                                   tool_quaternion(self.arm)))
        self.accepted += 1
        text = f'taught path of {len(pts)} points from {source}'
        self.get_logger().info(f'{text}: {np.round(pts, 3).tolist()}')
        return True, text

    def _reject(self, reason: str) -> tuple[bool, str]:
        self.rejected += 1
        self.get_logger().warn(f'rejected: {reason}')
        self.reject_pub.publish(String(data=reason))
        return False, reason

    # --- inputs --------------------------------------------------------------------------
    def _on_description(self, msg: String) -> None:
        arm = arm_from_description_message(self, msg, self.arm_name)
        if arm is None:
            return
        self.arm = arm
        self.get_logger().info(f'arm model received: {arm.spec.name}')
        if self._queued is not None:
            (points, frame), self._queued = self._queued, None
            self._teach(points, frame, 'teach_pendant/waypoints')

    def _on_waypoints(self, msg: PoseArray) -> None:
        try:
            points = waypoints_from_pose_array(msg, self.frame_id)
        except MessageError as exc:
            self._reject(f'teach_pendant/waypoints: {exc}')
            return
        if self.arm is None:
            self.get_logger().info('waypoints received before robot_description: checked '
                                   'when it arrives')
            self._queued = (points, msg.header.frame_id)
            return
        self._teach(points, msg.header.frame_id, 'teach_pendant/waypoints')

    def _on_point(self, msg: PointStamped) -> None:
        if msg.header.frame_id and msg.header.frame_id != self.frame_id:
            self._reject(f'teach_pendant/point: frame {msg.header.frame_id!r} not supported, '
                         f'give the points in {self.frame_id!r}')
            return
        p = msg.point
        self._pending.append(np.array([p.x, p.y, p.z], float))
        self.get_logger().info(f'pending point {len(self._pending)}: '
                               f'{np.round(self._pending[-1], 3).tolist()}')
        self._publish_pending()

    def _publish_pending(self) -> None:
        self.pending_pub.publish(points_to_pose_array(np.array(self._pending).reshape(-1, 3),
                                                      self.frame_id))

    def _on_commit(self, request: Trigger.Request, response: Trigger.Response
                   ) -> Trigger.Response:
        if self.arm is None:
            response.success = False
            response.message = 'no robot_description yet: cannot check reach'
            return response
        ok, text = self._teach(np.array(self._pending).reshape(-1, 3), '',
                               f'{len(self._pending)} pending point(s)')
        if ok:
            self._pending = []
            self._publish_pending()
        response.success, response.message = ok, text
        return response

    def _on_clear(self, request: Trigger.Request, response: Trigger.Response
                  ) -> Trigger.Response:
        n = len(self._pending)
        self._pending = []
        self._publish_pending()
        response.success, response.message = True, f'cleared {n} pending point(s)'
        return response


def main(args: list[str] | None = None) -> int:
    return run_node(TeachNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
