from glob import glob

from setuptools import find_packages, setup

package_name = 'huhr_sim_bridge'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/plants', glob('plants/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='HUHR maintainers',
    maintainer_email='huhr-maintainers@example.com',
    description='HUHR MuJoCo bridge',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'bridge_node = huhr_sim_bridge.bridge_node:main',
        ],
    },
)
