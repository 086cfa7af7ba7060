import glob
import os

from setuptools import find_packages, setup

package_name = 'fuzzy_hover_control'
# The workspace's parameter YAML (config/ at the workspace root) is installed
# with this package so that `ros2 run fuzzy_hover_control hover_bringup` finds
# it from any directory.
config_dir = os.path.join('..', '..', 'config')

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config',
         sorted(glob.glob(os.path.join(config_dir, '*.yaml'))
                + glob.glob(os.path.join(config_dir, '*.rviz')))),
        ('share/' + package_name + '/config/scenarios',
         sorted(glob.glob(os.path.join(config_dir, 'scenarios', '*.yaml')))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Fuzzy hover maintainers',
    maintainer_email='maintainers@fuzzy-hover.example.com',
    description='PD-like fuzzy altitude controller with PD and PID baselines.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'controller_node = fuzzy_hover_control.nodes.controller_node:main',
            'hover_bringup = fuzzy_hover_control.cli.entry_points:hover_bringup',
            'hover_results = fuzzy_hover_control.cli.results:main',
            'hover_record = fuzzy_hover_control.mission.recorder:main',
            'hover_tune = fuzzy_hover_control.cli.tune:main',
            'hover_view = fuzzy_hover_control.nodes.view_node:main',
        ],
    },
)
