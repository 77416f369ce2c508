"""ament_python packaging: `ros2 run contact_path_teach <node>` finds lib/contact_path_teach/."""

import os

from setuptools import find_packages, setup

package_name = 'contact_path_teach'


def share_files(*folders):
    """data_files for every file under these folders, in share/<package>/<same folder>."""
    entries = {}
    for folder in folders:
        for root, dirs, files in os.walk(folder):
            dirs[:] = sorted(d for d in dirs if d != '__pycache__')
            if files:
                entries.setdefault(os.path.join('share', package_name, root), []).extend(
                    sorted(os.path.join(root, name) for name in files))
    return sorted(entries.items())


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        *share_files('config', 'launch', 'models'),
    ],
    install_requires=['setuptools', 'numpy', 'scipy', 'pyyaml', 'mujoco', 'pin', 'rosbags',
                      'matplotlib', 'cma', 'example-robot-data', 'numba'],
    zip_safe=True,
    maintainer='contact_path_teach maintainers',
    maintainer_email='maintainers@contact-path-teach.invalid',
    description='Teach an arm a path by touching, from joint torques only.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'contact-path-teach = contact_path_teach.cli:main',
            'sim_bridge = contact_path_teach.nodes.sim_bridge:main',
            'contact_detector = contact_path_teach.nodes.contact_detector:main',
            'planner = contact_path_teach.nodes.planner:main',
            'teach = contact_path_teach.nodes.teach:main',
            'follower = contact_path_teach.nodes.follower:main',
            'recorder = contact_path_teach.nodes.recorder:main',
        ],
    },
)
