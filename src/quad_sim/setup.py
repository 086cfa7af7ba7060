from setuptools import find_packages, setup

package_name = 'quad_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        # the default vehicle's URDF (python -m quad_sim.urdf writes it; a test checks it is current)
        ('share/' + package_name + '/urdf', ['urdf/quad.urdf']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Fuzzy hover maintainers',
    maintainer_email='maintainers@fuzzy-hover.example.com',
    description='Nonlinear 6-DOF quadrotor simulator and vertical wind gusts.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim_node = quad_sim.nodes.sim_node:main',
            'disturbance_node = quad_sim.nodes.disturbance_node:main',
        ],
    },
)
